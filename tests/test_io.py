"""Every file goes through one atomic writer, one writer per output across threads as
across processes, and a link is written through (issue 40): a failed rewrite keeps the old
file and leaves no temporary file; a second study on one output in another thread is
refused; a symlinked output keeps being a link to the new data."""

import os
import resource
import threading
from pathlib import Path

import pytest

from derail.errors import InputError, OutputError
from derail.io import atomic_write, output_lock, write_text


def _limited(nbytes):
    """A file-size limit for the block (SIGXFSZ ignored, so a write past it fails EFBIG)."""
    import contextlib
    import signal

    @contextlib.contextmanager
    def block():
        old = resource.getrlimit(resource.RLIMIT_FSIZE)
        handler = signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (nbytes, old[1]))
        try:
            yield
        finally:
            resource.setrlimit(resource.RLIMIT_FSIZE, old)
            signal.signal(signal.SIGXFSZ, handler)
    return block()


def test_a_failed_rewrite_keeps_the_old_file(tmp_path):
    path = tmp_path / "table.csv"
    write_text(path, "old\n")
    with pytest.raises(OutputError, match="previous file"), _limited(1000):
        write_text(path, "x" * 100_000)
    assert path.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["table.csv"]  # no temporary file


def test_a_figure_rewrite_that_fails_keeps_the_old_figure(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from derail.plot.canvas import _save

    fig = Figure()
    fig.subplots().plot([0, 1], [0, 1])
    path = _save(fig, tmp_path / "f.png")
    before = path.read_bytes()
    big = Figure(figsize=(30, 30))
    big.subplots().plot(range(1000))
    with pytest.raises(OutputError), _limited(len(before) + 100):
        _save(big, path)
    assert path.read_bytes() == before and len(list(tmp_path.iterdir())) == 1


def test_an_interrupted_block_writes_nothing(tmp_path):
    path = tmp_path / "a.csv"
    write_text(path, "kept\n")
    with pytest.raises(KeyboardInterrupt), atomic_write(path) as f:
        f.write("half")
        raise KeyboardInterrupt
    assert path.read_text() == "kept\n" and len(list(tmp_path.iterdir())) == 1


def test_a_link_is_written_through(tmp_path):
    target = tmp_path / "data" / "t.csv"
    target.parent.mkdir()
    write_text(target, "old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    write_text(link, "new\n")
    assert link.is_symlink() and target.read_text() == "new\n"


def test_one_writer_per_output_across_threads(tmp_path):
    """Two threads of one program on one output: the second is refused at once (it once
    returned, and the file held one of the two points)."""
    path = tmp_path / "curve.h5"
    got = {}
    with output_lock(path):
        def other():
            try:
                with output_lock(path):
                    got["other"] = "held"
            except InputError as exc:
                got["other"] = str(exc)

        th = threading.Thread(target=other)
        th.start()
        th.join()
        with output_lock(path):  # the holding thread may take it again (its store)
            pass
    assert "another study of this program" in got["other"]
    with output_lock(path):  # free again once released
        pass
    assert not os.path.exists(str(path) + ".lock")


@pytest.mark.parametrize("signame", ["SIGINT", "SIGTERM"])
def test_a_signal_during_a_write_waits_for_it(tmp_path, signame):
    """Ctrl-C or SIGTERM in the middle of a trajectory's write: the write completes, then
    the signal acts (KeyboardInterrupt; SIGTERM noted for exit 143) -- it once printed
    'Exception ignored ... KeyboardInterrupt' and exited 0."""
    import signal

    from derail.cli import _app
    from derail.cli.util import signals_deferred

    path = tmp_path / "t.csv"
    _app._TERMINATED["on"] = False
    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    with pytest.raises(KeyboardInterrupt):
        with signals_deferred():
            with atomic_write(path) as f:
                f.write("first half, ")
                os.kill(os.getpid(), getattr(signal, signame))
                f.write("second half\n")
    assert path.read_text() == "first half, second half\n"
    assert _app._TERMINATED["on"] is (signame == "SIGTERM")
    _app._TERMINATED["on"] = False
    assert {s: signal.getsignal(s) for s in before} == before  # the handlers given back


def test_a_name_or_a_path_is_found_by_one_rule(tmp_path, monkeypatch):
    """An input given by name or path (a scenario, a vehicle, a targets file): a path that
    exists, else the bundled folder's NAME.toml for a name without a suffix, else the path as
    given."""
    from derail.io import named_file

    bundled = tmp_path / "bundled"
    monkeypatch.chdir(tmp_path)
    assert named_file("car", bundled) == bundled / "car.toml"
    (tmp_path / "car").write_text("")
    assert named_file("car", bundled) == Path("car")  # the file here, not the bundled one
    assert named_file("mine.toml", bundled).name == "mine.toml"
    assert named_file(tmp_path / "x.toml", bundled) == tmp_path / "x.toml"
