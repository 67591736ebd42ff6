"""What the writer tests write into (issue 25, class 1): a FIFO with its
reader, a symlink to a file, and private character devices: the kernel's
null (1, 3) and full (1, 7) devices as nodes in the test's own folder,
never the system's /dev/null (an old writer replaced the node it was given,
and as root that destroys /dev/null).

As root the node is made with mknod. The unprivileged pass
(tests/python/test_writers_unprivileged.py) cannot make nodes: root makes
them first, owned by the unprivileged user, in the folder OSS_TEST_DEVICES
names, and private_device() hard-links them into the test's folder (the
kernel lets an owner link a device node; the folder is on the same file
system). Elsewhere the test is skipped, with the reason."""

import os
import stat
import threading

import pytest

MINORS = {"null": 3, "full": 7}
DEVICES_ENV = "OSS_TEST_DEVICES"


def make_device(path, kind):
    """Makes the device node `kind` ('null' or 'full') at path (root only)."""
    os.mknod(path, 0o666 | stat.S_IFCHR, os.makedev(1, MINORS[kind]))


def private_device(tmp_path, name, minor):
    """tmp_path/name: a character device of our own with this minor (3 null,
    7 full), opened once to show that the file system allows devices."""
    kind = {v: k for k, v in MINORS.items()}[minor]
    dev = tmp_path / name
    premade = os.environ.get(DEVICES_ENV)
    try:
        if os.geteuid() == 0:
            make_device(dev, kind)
        elif premade:
            os.link(os.path.join(premade, kind), dev)
        else:
            pytest.skip(f"making a character device needs root (or {DEVICES_ENV} from the unprivileged pass)")
        open(dev, "wb").close()
    except OSError as e:
        pytest.skip(f"no character device can be made and opened in {tmp_path}: {e}")
    return dev


def fifo_with_reader(path):
    """A FIFO at path and a thread reading it to the end; returns received(),
    which waits (30 s at most) and gives the bytes read."""
    os.mkfifo(path)
    got = []
    reader = threading.Thread(target=lambda: got.append(open(path, "rb").read()), daemon=True)
    reader.start()

    def received():
        reader.join(30)
        assert not reader.is_alive(), f"{path}: the FIFO's reader got no end of file in 30 s"
        return got[0]
    return received


def symlink_to_file(folder, name, old=b"old"):
    """folder/name, a symlink to real/name (relative), which holds `old`;
    returns (link, target)."""
    (folder / "real").mkdir()
    target = folder / "real" / name
    target.write_bytes(old)
    link = folder / name
    link.symlink_to(os.path.join("real", name))
    return link, target
