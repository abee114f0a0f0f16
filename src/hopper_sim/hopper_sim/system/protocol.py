"""Lines a node prints that a launcher waits on (the recorder's matching and progress, the robot's start).

The recorder logs them through its logger; :mod:`.session` parses them from the streamed output.
"""

RECORDER_MATCHED = "publishers matched on:"
"""Then the comma-separated relative topic names whose publishers the recorder has matched."""
RECORDER_PROGRESS = "recording: bag time"
"""Then ``<seconds> s, <n> messages``."""
RECORDER_CLOSED = "received {received}, written {written} messages"
"""The recorder's last line: what it took from DDS and what it wrote."""
ROBOT_RUNNING = "robot running:"
"""The plant's realtime loop runs the robot (simulated time runs, or a robot on the system clock was
activated): ``hopper launch`` counts a realtime ``--duration`` from here."""
