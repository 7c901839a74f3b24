"""The study's populations and classes (`actiondecomp.populations`): a bundle records
populations by any name, the config's populations.classes assigns their classes."""

import pandas as pd
import pytest

from actiondecomp.bundle import Bundle, read_bundle, read_trials_table, write_bundle
from actiondecomp.populations import apply_populations, check_population_classes, class_order, label_classes


def _trials():
    return pd.DataFrame({"trial_id": ["a1", "a2", "o1"], "participant": ["p1", "p2", "p3"],
                         "population": ["athletes", "athletes", "lab_other"]})


def test_a_population_without_a_class_is_one_line_naming_the_config_key():
    with pytest.raises(ValueError) as err:
        apply_populations(_trials(), ["athletes"], {"lab_other": "adult"})
    text = str(err.value)
    assert "\n" not in text and text.startswith("config populations.classes:")
    assert "['athletes']" in text
    with pytest.raises(ValueError, match="populations.classes"):
        class_order({}, ["athletes"])
    with pytest.raises(ValueError, match="populations.classes"):
        check_population_classes(["athletes"], {"athletes": ""})


def test_classes_come_from_the_config_whatever_the_bundle_says():
    table = _trials().assign(dev_class=["td_child", "", "adult"])
    out = apply_populations(table, ["athletes"], {"athletes": "elite"})
    assert list(out["trial_id"]) == ["a1", "a2"] and set(out["dev_class"]) == {"elite"}
    # a population left out of the order needs no class
    check_population_classes(["athletes"], {"athletes": "elite"})


def test_a_bundle_without_dev_class_is_written_and_read(tmp_path):
    import numpy as np

    trials = _trials().assign(sex="", age=float("nan"), frame_rate=100.0, n_frames=30, source="x.mot", notes="")
    write_bundle(Bundle(trials, [np.zeros((30, 6))] * 3), tmp_path / "b")
    back = read_bundle(tmp_path / "b")
    assert "dev_class" not in back.trials.columns
    assert list(read_trials_table(tmp_path / "b")["population"]) == ["athletes", "athletes", "lab_other"]
    out = apply_populations(back.trials, ["athletes", "lab_other"], {"athletes": "elite", "lab_other": "adult"})
    assert list(out["dev_class"]) == ["elite", "elite", "adult"]


def test_label_classes_keeps_every_row_and_the_recorded_class_of_a_population_without_one():
    table = pd.DataFrame({"trial_id": ["a", "b", "c"], "population": ["p1", "p2", "other"],
                          "dev_class": ["", "old", "kept"]})
    out = label_classes(table, {"p1": "x", "p2": "y"})
    assert list(out["trial_id"]) == ["a", "b", "c"]
    assert list(out["dev_class"]) == ["x", "y", "kept"]
    assert list(table["dev_class"]) == ["", "old", "kept"]  # the input is not changed
