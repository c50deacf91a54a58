# The paper's Fig. 1 as a catalogue of real parts (costs are illustrative).
# Labels read colour/distance/lidar-pattern, so two parts derive their readings
# from a field of the label; the distance sensor is noisy: its "med" reading
# also shows at far range, so it is written out reading by reading.
separator: /
components:
  camera:
    cost: 30
    field: 0
  distance:
    cost: 10
    readings:
      near: [white/near/-E--, white/near/-E-W, white/near/NES-]
      med: [white/med/N-S-, gray/far/N-SW, red/far/N-SW, white/far/----, white/far/N---,
            white/far/N-S-, white/far/N-SW]
      far: [gray/far/N-SW, red/far/N-SW, white/far/----, white/far/N---, white/far/N-S-,
            white/far/N-SW]
  lidar:
    cost: 20
    field: 2
