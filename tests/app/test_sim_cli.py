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


def test_a_short_sim_writes_the_report_with_the_issue_keys_and_the_default_pursuit(tmp_path):
    import json

    out = tmp_path / "run"
    assert main(["sim", "--duration", "0.3", "--width", "160", "--height", "120", "--rtl-epochs", "0",
                 "--no-video", "--quiet", "--out", str(out)]) == 0
    report = json.loads((out / "report.json").read_text())
    keys = ("scenario", "seed", "epochs", "epoch_us", "snn_hit_rate", "cnn_hit_rate", "fused_hit_rate",
            "fused_chase_hit_rate", "vibe_hit_rate", "median_err_px", "outputs_per_s", "prey_in_view_fraction", "rtl_bit_exact",
            "rtl_epochs_compared", "rtl_cycles_per_event", "rtl_epoch_end_cycles", "events_dropped")
    assert not [k for k in keys if k not in report]
    assert (report["scenario"], report["seed"], report["epoch_us"], report["rtl_epochs_compared"]) == ("default", 0, 1000, 0)
    # 300 epochs of 1 ms, and a 301st when events fall at exactly the last step's time (the chase
    # closes it, as test_closed_loop checks): which one depends on the path the detector steers
    assert report["epochs"] in (300, 301) and report["events_dropped"] == 0
    assert report["camera_mount"] == "level"  # the scenario default
    assert report["simulator_version"] == 2 and 0.0 <= report["prey_occluded_fraction"] <= 1.0
    assert report["sim_stats"]["prey_inside_obstacle_steps"] == 0 and report["sim_stats"]["frames"] >= 9
    pursuit = report["pursuit"]
    assert pursuit["mode"] == "track" and pursuit["track_gains"]["acquire_score"] == 0.4
    assert pursuit["track_gains"]["associate"] is True  # the track picks the fusion's CNN box
    assert set(pursuit["track"]) == {"acquisitions", "switches", "losses", "accepted", "rejected", "cnn_picks",
                                     "pass_turns"}
    assert pursuit["pass_gains"]["range_m"] == 3.0  # the track pursuit turns after a target that flew past
    assert 0 <= pursuit["track"]["cnn_picks"] <= report["cnn_inferences"]
    assert (out / "trajectories.png").stat().st_size > 0 and not list(out.glob("*.tmp*"))


def test_the_authors_pursuit_reports_no_track_and_the_camera_mount_option_overrides_the_scenario(tmp_path):
    import json

    out = tmp_path / "run"
    assert main(["sim", "--duration", "0.1", "--width", "160", "--height", "120", "--rtl-epochs", "0",
                 "--no-video", "--quiet", "--pursuit", "authors", "--camera-mount", "rigid", "--out", str(out)]) == 0
    report = json.loads((out / "report.json").read_text())
    pursuit = report["pursuit"]  # it runs no target track
    assert pursuit["mode"] == "authors" and pursuit["track"] is None and pursuit["track_gains"] is None
    assert pursuit["pass_gains"] is None
    assert report["camera_mount"] == "rigid"
