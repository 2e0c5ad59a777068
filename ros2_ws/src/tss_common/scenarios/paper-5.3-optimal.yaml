# Paper Sec. 5.3 with the optimal profile: both satellites are rigid bodies and the
# tether is attached 0.2 m from each centre of mass along body z (the attachment
# points face each other), so the tether force drives the attitudes.
base: paper-5.2.1-optimal
description: "Paper Sec. 5.3: rigid satellites with attachment offsets, optimal profile"
master:
  rigid: true
  attachment_offset_m: [0.0, 0.0, 0.2]
subsatellite:
  rigid: true
  attachment_offset_m: [0.0, 0.0, -0.2]
