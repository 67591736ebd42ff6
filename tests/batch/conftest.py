"""oss_compare (and the add-on oss_material it reads the native module through)
are importable from the source tree (python-addon/)."""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "python-addon"))
