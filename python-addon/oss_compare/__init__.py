"""Headless batch comparisons (oss-compare): job parsing and planning (job.py,
bpy-free), the Blender-side renderer (worker.py), the driver that runs one
Blender per engine (cli.py) and the report (report.py, OpenImageIO)."""
