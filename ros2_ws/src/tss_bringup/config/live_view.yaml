# Parameters of live_view (copy and pass with --ros-args --params-file FILE).
live_view:
  ros__parameters:
    host: 127.0.0.1          # address the Foxglove WebSocket server binds (loopback; 0.0.0.0 to share)
    port: 8765               # its TCP port (0: any free port, printed at start)
    scene_rate_hz: 30.0      # most 3-D scene updates per second of wall time [Hz]; the series gets every sample
