"""The other side of grantraj's pipe hand-off (docs/file-format.md, "Pipes"), written
from the protocol alone, so that each side of the C++ implementation is tested against
an independent one.

  handoff_peer.py read            as the reader: announce a spool, read stdin, print
                                  "handoff BYTES" or "stream BYTES", and the document's
                                  top-level groups
  handoff_peer.py write DOC       as the writer: wait for the reader's announcement,
                                  copy DOC onto its spool, send the record
"""
import os
import shutil
import sys
import tempfile
import time

MAGIC = b"\x89GRANTRAJ-HANDOFF "


def marker(fd):
    return os.path.join(os.environ.get("TMPDIR") or "/tmp", f"grantraj-pipe-{os.fstat(fd).st_ino}")


def read():
    fd, spool = tempfile.mkstemp(prefix="peer-spool-", dir=os.environ.get("TMPDIR") or "/tmp")
    os.close(fd)
    m = marker(0)
    with open(m + ".tmp", "w") as f:
        f.write(f"{os.getpid()}\n{spool}\n")
    os.rename(m + ".tmp", m)
    data = sys.stdin.buffer.read()
    os.unlink(m)
    try:
        if data.startswith(MAGIC):
            n = int(data[len(MAGIC):].split(b"\n")[0])
            assert os.path.getsize(spool) == n, (os.path.getsize(spool), n)
            how, path = "handoff", spool
        else:
            with open(spool, "wb") as f:
                f.write(data)
            how, path, n = "stream", spool, len(data)
        import h5py  # after the announcement: it takes a while to import

        with h5py.File(path, "r") as f:
            print(how, n, " ".join(sorted(f.keys())))
    finally:
        os.unlink(spool)


def write(doc):
    m = marker(1)
    for _ in range(400):
        if os.path.exists(m):
            break
        time.sleep(0.05)
    with open(m) as f:
        pid, spool = f.read().split("\n")[:2]
    assert os.readlink(f"/proc/{pid}/fd/0") == f"pipe:[{os.fstat(1).st_ino}]"
    shutil.copyfile(doc, spool)
    sys.stdout.buffer.write(MAGIC + str(os.path.getsize(doc)).encode() + b"\n")


if __name__ == "__main__":
    read() if sys.argv[1] == "read" else write(sys.argv[2])
