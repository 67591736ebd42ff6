cd /work/main/tests/blender
for f in test_groundtruth.py test_scene_lit.py test_export_modes.py test_hostile_inputs.py test_scene_edits.py; do
  echo "=== $f"
  env PYTHONPATH=/work/main/build-sid/plugin OSS_VENV=/work/main/.venv OSS_SPHERE_RENDERS=/work/main/build-sid/tests/sphere_renders \
    blender -b --factory-startup --python-use-system-env --python-exit-code 1 --python run_pytest.py -- -q -p no:cacheprovider --durations=15 $f 2>&1 | grep -E "^[0-9.]+s |passed|failed"
done
