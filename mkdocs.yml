site_name: jpsd
site_description: Every robot sensor that suffices to solve a planning problem
repo_url: https://github.com/jpsd/jpsd
docs_dir: docs
site_dir: site
strict: true
theme:
  name: readthedocs
  navigation_depth: 3
hooks:
  - scripts/mkdocs_hooks.py   # cli.md from the argparse parser, example.md from the notebook
exclude_docs: |
  *.json
  *.ipynb
  !world.schema.json
  !catalogue.schema.json
nav:
  - Getting started: index.md
  - Concepts: concepts.md
  - Worked example (notebook): example.md
  - Importing worlds: import.md
  - ROS maps and parts: rosmap.md
  - CLI reference: cli.md
  - API reference: api.md
  - File formats: format.md
  - Semantics (what jpsd chose): semantics.md
  - Encodings: encoding.md
  - Benchmarks: benchmarks.md
  - Benchmark history: history.md
  - Reliability: reliability.md
  - The paper's results: results.md
  - The paper's explicit search: baseline.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
validation:
  omitted_files: info
  absolute_links: info
  unrecognized_links: warn
