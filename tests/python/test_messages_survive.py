"""Messages that survive the binding (issue 25, class 5): a preset file in
Latin-1, UTF-16 or invalid UTF-8 gives the module a whole, one-line
ValueError (pybind11 alone made it an empty one), with the bytes that are
not UTF-8 shown as \\xNN, the same message oss-glsl prints."""

import os
import pathlib
import subprocess

import pytest

import oss

HEAD = '{"format": "oss-preset", "version": 1, "name": "'
TAIL = '", "model": "oss", "mode": "scene", "values": {}}\n'

# (file bytes, text the message shows)
ENCODINGS = {
    "latin-1": ((HEAD + "caf\u00e9" + TAIL).encode("latin-1"), "last read: '\"caf\\xe9\"'"),
    "utf-16": ((HEAD + "caf\u00e9" + TAIL).encode("utf-16"), "is UTF-16 text"),
    "utf-16-le": ((HEAD + "caf\u00e9" + TAIL).encode("utf-16-le"), "parse error at line 1, column 2"),
    "invalid-utf-8": (HEAD.encode() + b"ab\xff\xfe\xc3" + TAIL.encode(), "last read: '\"ab\\xff'"),
}


def oss_glsl():
    """oss-glsl of this build: $OSS_GLSL, or build/glsl beside the module's build/plugin."""
    return os.environ.get("OSS_GLSL") or str(pathlib.Path(oss.__file__).resolve().parent.parent / "glsl" / "oss-glsl")


@pytest.fixture(params=sorted(ENCODINGS))
def bad_file(request, tmp_path):
    content, shown = ENCODINGS[request.param]
    path = tmp_path / f"{request.param}.json"
    path.write_bytes(content)
    return path, shown


@pytest.mark.parametrize("read", [oss.load_preset_file, oss.Material.from_file])
def test_the_message_is_whole_and_escaped(bad_file, read):
    path, shown = bad_file
    with pytest.raises(ValueError) as info:
        read(str(path))
    message = str(info.value)
    assert message.startswith(f"preset file '{path}': ") and "\n" not in message, repr(message)
    assert shown in message, repr(message)
    assert message.encode("utf-8").decode("utf-8") == message  # a str Python can print anywhere


def test_the_module_and_oss_glsl_say_the_same(bad_file):
    path, _ = bad_file
    glsl = oss_glsl()
    if not os.access(glsl, os.X_OK):
        pytest.skip(f"oss-glsl not found at {glsl} (build the target oss-glsl, or set OSS_GLSL)")
    with pytest.raises(ValueError) as info:
        oss.load_preset_file(str(path))
    p = subprocess.run([glsl, "--preset-file", str(path)], capture_output=True)
    assert p.returncode == 2
    assert p.stderr.decode("utf-8") == f"oss-glsl: error: {info.value}\n"
