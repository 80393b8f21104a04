"""Clip file formats (BVH; CMU ASF/AMC) and the bounds every number read from them must keep."""

MIN_FPS, MAX_FPS = 1.0, 1000.0   # a frame rate outside this is a damaged header or a wrong --fps
MAX_VALUE = 1e6                  # no offset, position (file units) or angle (degrees) is larger
