"""The train figure: a row per car, the car that derailed first on top, readable text."""

from derail.plot import train_figure as train

from .figure_text import _check


def test_the_car_that_derailed_first_is_drawn_on_top(drawn, tmp_path):
    """Three cars joined, 1.5 Hz at 200 mm: the train derails (far past the car's 130 mm
    limit); the top row is the car the message names, every row names its car and the
    derailment is marked in every panel."""
    from derail.run.trainset import simulate_train

    res = simulate_train({"duration": 3.0, "excitation": {"lateral": {
        "type": "artificial", "amplitude": 0.2, "frequency": 1.5, "t_start": 0.5}}}, cars=3)
    assert res.derailed
    train.train_figure(res, tmp_path / "t.png")
    (fig,) = drawn
    rows = [ax.get_ylabel() for ax in fig.axes[::2]]
    assert rows[0] == f"car {res.derail_car}" and sorted(rows) == ["car 1", "car 2", "car 3"]
    assert all(any(ln.get_label() == "derailment" or ln.get_xdata()[0] == res.derail_time
                   for ln in ax.get_lines()) for ax in fig.axes)
    assert train.car_order(res)[0] == res.derail_car - 1
    _check(drawn)
