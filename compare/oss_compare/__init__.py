"""oss-compare, the headless batch comparisons: job parsing and planning
(job.py, bpy-free), the Blender-side renderer (worker.py, run by each Blender
worker with the add-on oss_material beside this package on sys.path), the
driver (cli.py: the options, the run, the fit and the reference cache),
the local runner of Blender workers and their protocol (runner.py;
cluster.py runs the same chunks on Dask, as dask_task.py's tasks), the
progress line (progress.py), the report (report.py, OpenImageIO) and the
README's picture (docs.py).

Not part of the Blender add-on (neither runs in Blender's UI): a package of its
own beside python-addon/oss_material, run as build/bin/oss-compare from the
source tree or as bin/oss-compare after cmake --install."""
