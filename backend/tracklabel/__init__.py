"""Tracklabel: human annotation of long-range point tracks in video (the ITTO protocol)."""

import logging
import os

# A library's log lines reach a handler only where the application sets one up (the server
# does): without this, Python would print warnings bare on stderr, and the CLI, which reports
# them itself, would show each one twice.
logging.getLogger(__name__).addHandler(logging.NullHandler())

# FFmpeg (inside OpenCV) writes its own complaints about damaged files straight to stderr
# ("[mjpeg @ 0x…] overread 8"); ingest reports what they mean (frames decoded versus claimed),
# so they are silenced unless an operator asks for them (e.g. OPENCV_FFMPEG_LOGLEVEL=24). Set
# before anything imports cv2.
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
