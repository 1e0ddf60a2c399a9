"""A pause inside a run-file write that a test controls (tests/test_kills.py), for any writer that
saves with numpy.savez into an open file, the scene's old writer as well as its new one.

Every Python started with this folder on PYTHONPATH imports it (YADE's as well as Snakemake's and the
jobs'). Only with PAUSE_WRITE_IN=<directory> and PAUSE_WRITE_CLAIM=<file> in the environment does it do
anything: then the first numpy.savez into a file in <directory> (of all the processes that have this
environment) writes the file's contents, claims the pause by creating <file> holding the path of the
file being written, and waits with that file open, until it is killed or, with PAUSE_WRITE_RELEASE=<file>,
until that file exists; then the write goes on. Other writes go on at once."""

import os

if os.environ.get("PAUSE_WRITE_IN"):
    import time

    import numpy

    _savez = numpy.savez

    def _path_of(file):
        if hasattr(file, "fileno"):
            return os.readlink(f"/proc/self/fd/{file.fileno()}")
        return os.path.abspath(os.fspath(file))

    def _claim(path):
        claim = os.environ["PAUSE_WRITE_CLAIM"]
        try:
            fd = os.open(claim + ".part", os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return False
        os.write(fd, f"{path}\n{os.getpid()}\n".encode())
        os.close(fd)
        os.rename(claim + ".part", claim)  # the claim appears whole
        return True

    def savez(file, *args, **kwds):
        _savez(file, *args, **kwds)
        path = _path_of(file)
        if os.path.dirname(path) == os.path.realpath(os.environ["PAUSE_WRITE_IN"]) and _claim(path):
            if hasattr(file, "flush"):
                file.flush()
            release = os.environ.get("PAUSE_WRITE_RELEASE")
            while not (release and os.path.exists(release)):
                time.sleep(0.05)

    numpy.savez = savez
