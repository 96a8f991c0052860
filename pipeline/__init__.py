"""lsd-study pipeline: configuration to lsd_core objects, studies, storage and reports."""
