"""`python -m pymodel sim` refuses bad options before it runs anything."""

from pymodel.cli import main


def test_bad_set_and_cruise_speed_are_clear_errors(capsys):
    assert main(["sim", "--set", "cnn_score_threshold=2"]) == 2
    assert "--set: cnn_score_threshold=2: invalid SnnConfig: cnn_score_threshold must be in [0, 1)" in \
        capsys.readouterr().err
    assert main(["sim", "--set", "no_such_field=1"]) == 2
    assert "expected <SnnConfig field>=v1,v2,..." in capsys.readouterr().err
    assert main(["sim", "--cruise-speed", "0"]) == 2
    assert "--cruise-speed: 0.0: must be in (0, 20] m/s" in capsys.readouterr().err
