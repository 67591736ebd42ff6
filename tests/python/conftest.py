"""Makes the `oss` module and the numpy reference importable.

CTest sets PYTHONPATH to the module's build folder; run by hand, the default
build folder `build/plugin` is used.
"""

import os
import sys

ROOT = os.environ.get("OSS_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "bench"))
if not any(os.path.exists(os.path.join(p, "oss")) or p.endswith("plugin") for p in sys.path):
    sys.path.insert(0, os.path.join(ROOT, "build", "plugin"))
