"""The record studies' stores: a critical scale is judged by its own runs."""





def test_a_critical_scale_is_judged_by_its_runs():
    from derail.studies.engine.points import ScalePoint, ScaleRun
    from derail.studies.records.record_file import scale_unproven
    from derail.studies.records.record_options import RecordOptions

    o = RecordOptions("kobe-ns", tol=0.02).validated()

    def run(scale, derailed):
        return ScaleRun(scale=scale, polarity=1, derailed=derailed,
                        mode="jumping" if derailed else "", wheel=6 if derailed else -1,
                        rocking=derailed, time_s=8.7 if derailed else float("nan"),
                        max_q_over_p=1.0)

    runs = [run(1.0, False), run(1.02, True), run(2.0, True)]
    good = ScalePoint(polarity=1, critical_scale=1.02, mode="jumping", rocking=True, wheel=6,
                      time_s=8.7, runs=runs)
    assert scale_unproven(good, o) is None
    import dataclasses

    for change, words in (({"wheel": 7}, "stored wheel"), ({"mode": "mounting"}, "stored mode"),
                          ({"time_s": 5.3}, "stored time_s"),
                          ({"critical_scale": 0.9}, "no derailing run"),
                          ({"runs": runs[1:]}, "no safe run within tol")):
        assert words in scale_unproven(dataclasses.replace(good, **change), o), change
