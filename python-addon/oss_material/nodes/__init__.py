"""Node groups of the three models, built from Blender's standard nodes."""
