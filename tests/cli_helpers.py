"""What the `crowdnav-eval` tests share: quick sweep flags and the one-line refusal check."""

from crowdnav_bench.eval.cli import main

FAST = ["--goals", "2", "--peds", "2", "--time-limit", "20", "--no-progress"]


def fails_with(capsys, argv, *words):
    """``crowdnav-eval argv`` exits 2 with one line on stderr holding every word."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("crowdnav-eval: error: ")
    for word in words:
        assert word in err, err
    return err
