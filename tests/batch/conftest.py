"""oss_compare (compare/) and the add-on oss_material it reads the native
module through (python-addon/) are importable from the source tree."""

import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path[:0] = [os.path.join(ROOT, "compare"), os.path.join(ROOT, "python-addon")]
