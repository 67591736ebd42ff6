"""The report's image files (OpenImageIO): the rendered EXRs read as float
RGBA, linear scene-referred RGBA through Blender's OCIO config to
display-referred RGB, 8-bit PNGs (encoded here), and every file written
through the core's writer (oss_compare.files). bpy-free."""

import struct
import zlib

import numpy as np

from oss_material.native import load as _load_native  # the add-on's guarded import, bpy-free

from . import files

# The OCIO config of Debian's Blender, as the core's GLSL export knows it.
BLENDER_OCIO = _load_native().BLENDER_OCIO_CONFIG
DISPLAY = "sRGB"


def write_text(path, text):
    """The text file at path, through the core's writer (files.write)."""
    files.write(path, text)


def load(path):
    """The image at path as a float32 (height, width, channels) array."""
    import OpenImageIO as oiio
    # ImageBuf reads through OpenImageIO's shared cache, which keeps a file's
    # pixels by name: an image rendered again under the same name (a fit's
    # rows, checked and rendered again) would read as it was before.
    oiio.ImageCache(True).invalidate(path)
    buf = oiio.ImageBuf(path)
    px = buf.get_pixels(oiio.FLOAT)
    if px is None or buf.has_error:
        raise RuntimeError(f"cannot read {path}: {buf.geterror()}")
    return np.asarray(px)


def to_display(linear_rgba, view="Standard"):
    """Linear scene-referred RGBA -> display-referred RGB in [0, 1]: OpenImageIO's
    ociodisplay from Blender's 'Linear' to the display sRGB and `view`."""
    import OpenImageIO as oiio
    spec = oiio.ImageSpec(linear_rgba.shape[1], linear_rgba.shape[0], 4, oiio.FLOAT)
    buf = oiio.ImageBuf(spec)
    buf.set_pixels(oiio.ROI(), np.ascontiguousarray(linear_rgba, dtype=np.float32))
    out = oiio.ImageBufAlgo.ociodisplay(buf, DISPLAY, view, "Linear", colorconfig=BLENDER_OCIO)
    if out.has_error:
        raise RuntimeError(f"OCIO display transform failed: {out.geterror()}")
    return np.clip(np.asarray(out.get_pixels(oiio.FLOAT))[:, :, :3], 0.0, 1.0)


def encode_png(rgb):
    """Display-referred RGB in [0, 1] as the bytes of an 8-bit PNG, made in
    memory (OpenImageIO's PNG writer reports success on a short write, a full
    disk among them, and leaves a truncated file). Each value is quantised as
    OpenImageIO quantises floats, floor(255 x + 0.5) after clamping to [0, 1]
    (NaN as 0); each row has PNG's Up filter (its difference from the row
    above), then zlib; no colour chunk, which viewers read as sRGB."""
    h, w = rgb.shape[:2]
    x = np.nan_to_num(np.asarray(rgb, dtype=np.float32)[:, :, :3], nan=0.0)
    rows = np.floor(np.clip(x, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8).reshape(h, 3 * w)
    up = rows.copy()
    up[1:] -= rows[:-1]  # modulo 256, as the filter is defined
    raw = np.concatenate([np.full((h, 1), 2, dtype=np.uint8), up], axis=1).tobytes()

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))


def write_png(path, rgb):
    """Display-referred RGB in [0, 1] as an 8-bit PNG (encode_png), through
    the core's writer."""
    files.write(path, encode_png(rgb))
