# Paper Sec. 5.3 with the improved profile: rigid satellites, attachment offsets
# [0, 0, 0.2] m (master) and [0, 0, -0.2] m (subsatellite).
base: paper-5.2.2-improved
description: "Paper Sec. 5.3: rigid satellites with attachment offsets, improved profile"
master:
  rigid: true
  attachment_offset_m: [0.0, 0.0, 0.2]
subsatellite:
  rigid: true
  attachment_offset_m: [0.0, 0.0, -0.2]
