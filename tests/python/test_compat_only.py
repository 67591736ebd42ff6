"""Every Blender-version difference goes through python-addon/oss_material/
compat.py: no other file of the add-on, the batch tool (compare/), the scenes or the
Blender tests names a version-specific identifier."""

import os
import re

ROOT = os.environ.get("OSS_SOURCE_DIR") or os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
COMPAT = os.path.join("python-addon", "oss_material", "compat.py")
FOLDERS = ("python-addon", "compare", "scenes", os.path.join("tests", "blender"), os.path.join("tests", "batch"))

# Identifiers that exist in some of the supported Blenders only, or mean
# different things in them (ARCHITECTURE.md, "Newer Blenders").
KNOWN = [
    r"BLENDER_EEVEE(_NEXT)?\b",                     # EEVEE's engine id
    r"RANDOM_WALK(_SKIN)?\b",                       # subsurface methods
    r"[\"']Subsurface( Weight| Color| Scale)?[\"']",  # Principled v1 / v2 inputs
    r"[\"']SHARP[\"']",                             # Glass distribution (3.x only)
    r"\btree\.(inputs|outputs)\b|node_tree\.(inputs|outputs)\b|\.interface\.",  # group interface
    r"\bshadow_method\b|\buse_transparent_shadow\b",  # EEVEE's shadows of a material
    r"\buse_soft_shadows\b|\bshadow_cube_size\b|\bshadow_cascade_size\b",  # EEVEE (legacy) settings
    r"ShaderNodeBsdfAnisotropic",                   # the 3.x anisotropic node
    r"bpy\.app\.version\b",                         # version tests themselves
    r"\bmedia_type\b",                               # 5.x image formats
    r"\bGPUShader\(",                                # the GPU module's constructor (gone in 5.x)
    r"\baction\.fcurves\b|\bchannelbag\b",            # F-curves of an action (slotted in 4.4+, 5.x)
    r"inputs\[[\"']Thickness[\"']\]",                # EEVEE Next's Material Output thickness
    r"\.use_nodes\b",                                 # deprecated in 5.x (compat.enable_nodes)
    r"\bpanorama_type\b",                            # the camera's panorama (Cycles' own in 3.x)
    r"\bis_modifier\b",                              # a Geometry Nodes group's modifier flag (4.0+)
    r"\bprobe_resolution\b|\bshadow_pool_size\b",     # EEVEE Next's world probe and shadow pool
]


def _files():
    for folder in FOLDERS:
        for base, _, names in os.walk(os.path.join(ROOT, folder)):
            for name in names:
                if name.endswith(".py"):
                    yield os.path.relpath(os.path.join(base, name), ROOT)


def test_no_file_outside_compat_names_a_version_specific_identifier():
    found = []
    for rel in _files():
        if rel == COMPAT:
            continue
        for n, line in enumerate(open(os.path.join(ROOT, rel), encoding="utf-8"), 1):
            code = line.split("#", 1)[0]
            for pattern in KNOWN:
                if re.search(pattern, code):
                    found.append(f"{rel}:{n}: {line.strip()}")
    assert not found, "version-specific identifiers outside compat.py:\n" + "\n".join(found)


def test_compat_names_each_known_identifier():
    # The list above is what compat.py handles: a pattern it does not contain
    # is stale.
    text = open(os.path.join(ROOT, COMPAT), encoding="utf-8").read()
    for pattern in KNOWN:
        assert re.search(pattern, text), pattern
