# deployment-dispersed-open-loop flown with the feedback winch (winch.mode: feedback,
# docs/closed-loop.md): same plan, same dispersions (mass, ejection, drag; exact winch).
# The state is sampled at 10 Hz (output.rate_hz, winch.feedback.rate_hz) so that the
# tension guard acts within the axial period of the short tether at the start (0.9 s at
# 10 m).  The reel runs free until the controller takes over (the ejection draws the
# tether off it): the first command starts from the winch velocity measured at t = 0
# (start_velocity: measured).
description: "Default deployment under mass, ejection and drag dispersions, feedback winch (ANCF-ALE), to 5000 s"
base: deployment-dispersed-open-loop
output:
  rate_hz: 10.0
winch:
  mode: feedback
  feedback:
    rate_hz: 10.0
    start_velocity: measured
