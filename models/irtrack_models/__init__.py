"""PyTorch reference definitions of the irtrack detectors (YOLO11 with P3-5, P2345 and
AFPN-P2345-C3k2 necks, YOLOv8- or YOLO11-style heads). Module and parameter names follow
ultralytics' layout (`model.<i>.<submodule>...`), so a state_dict trained there loads."""
