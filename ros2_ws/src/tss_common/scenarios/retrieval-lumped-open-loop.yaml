# retrieval-ancf-open-loop on the lumped-mass tether (beads every 30 m; the bead next to
# the winch is absorbed each time the winch segment falls below tether.merge_length_m,
# tss_dynamics/lumped.py).  Compare retrieval-lumped-closed-loop.
description: "Retrieval 600 m -> 100 m in 3000 s under dispersions, open loop (lumped)"
base: retrieval-ancf-open-loop
model: lumped
