"""Numbers the prose pages quote from the record (jcfpm.reporting.citations): filled from its data, and a
number typed by hand or left from an older record found."""
import json

import pandas as pd
import pytest

from jcfpm.errors import InputError
from jcfpm.reporting.citations import fill, stale
from jcfpm.reporting.tables import write_table


@pytest.fixture
def record(tmp_path):
    rec = tmp_path / "docs" / "record"
    t = pd.DataFrame(dict(quantity=["ucs", "strain_at_peak"], unit=["Pa", "1"], jcfpm_mean=[12.95e6, 0.002098]))
    write_table(t, rec / "data" / "tables" / "table_5_1.csv", units={"jcfpm_mean": "{unit}"})
    size = pd.DataFrame(dict(radius=[0.25e-3, 0.5e-3], ucs=[16.1e6, 15.46e6]))
    write_table(size, rec / "data" / "tables" / "size_convergence.csv", units={"radius": "m", "ucs": "Pa"})
    (rec / "data" / "confinement").mkdir(parents=True)
    (rec / "data" / "confinement" / "summary.json").write_text(json.dumps(dict(fit=dict(k=5.9213), ratio=[5.1, 6.6])))
    return rec


def test_markers_are_filled_from_the_record_as_links_to_their_data(record, tmp_path):
    page = tmp_path / "docs" / "studies.md"
    text = ("UCS <!--rec tables/table_5_1.csv quantity=ucs jcfpm_mean MPa .2f-->13.00<!--/rec--> MPa; "
            "at 0.25 mm <!--rec tables/size_convergence.csv radius=0.00025 ucs MPa .1f-->?<!--/rec--> MPa;\n"
            "k <!--rec confinement/summary.json fit.k .2f-->old<!--/rec-->, "
            "ratio <!--rec confinement/summary.json ratio.1-->x<!--/rec-->\n")
    page.write_text(text)
    got = fill(text, page, record)
    assert "-->[12.95](record/data/tables/table_5_1.csv)<!--/rec--> MPa" in got
    assert "-->[16.1](record/data/tables/size_convergence.csv)<!--/rec-->" in got  # 0.25e-3 compared as a number
    assert "-->[5.92](record/data/confinement/summary.json)<!--/rec-->" in got
    assert "-->[6.6](record/data/confinement/summary.json)<!--/rec-->" in got
    assert [s[0] for s in stale(page, record)] == [1, 1, 2, 2]  # every number was typed, none from the record
    page.write_text(got)
    assert stale(page, record) == [] and fill(got, page, record) == got
    readme = tmp_path / "README.md"  # the link is relative to the page
    assert "(docs/record/data/confinement/summary.json)" in fill(text, readme, record)


@pytest.mark.parametrize("marker, message", [
    ("<!--rec tables/table_5_1.csv jcfpm_mean-->1<!--/rec-->", "(no row keys) matches 2 rows, not one"),
    ("<!--rec tables/table_5_1.csv quantity=young jcfpm_mean-->1<!--/rec-->", "quantity=young matches 0 rows"),
    ("<!--rec tables/table_5_1.csv quantity=ucs mean-->1<!--/rec-->", "no column 'mean'; columns: quantity"),
    ("<!--rec tables/table_5_1.csv quantity=ucs jcfpm_mean psi-->1<!--/rec-->", "'psi' is neither a unit"),
    ("<!--rec tables/nothing.csv quantity=ucs jcfpm_mean-->1<!--/rec-->", "tables/nothing.csv: not in the record"),
    ("<!--rec confinement/summary.json fit.slope-->1<!--/rec-->", "no 'fit.slope' (at 'slope')"),
    ("<!--rec confinement/summary.json fit-->1<!--/rec-->", "'fit' is not one value"),
    ("<!--rec tables/table_5_1.csv quantity=ucs jcfpm_mean-->1 and no end", "has no <!--/rec-->"),
])
def test_a_marker_that_cannot_be_filled_names_the_page_line_and_what_is_wrong(record, tmp_path, marker, message):
    page = tmp_path / "docs" / "p.md"
    with pytest.raises(InputError, match="p.md") as e:
        fill("# title\n\n" + marker + "\n", page, record)
    assert message in str(e.value)


def test_a_marker_shown_in_code_is_an_example_and_stays(record, tmp_path):
    page = tmp_path / "docs" / "how.md"
    text = ("Write `<!--rec SOURCE FIELD-->` like this:\n\n```markdown\n"
            "UCS <!--rec tables/table_5_1.csv quantity=ucs jcfpm_mean MPa .2f-->[1.00](x)<!--/rec-->\n```\n"
            "and <!--rec confinement/summary.json fit.k .3g-->0<!--/rec-->.\n")
    got = fill(text, page, record)
    assert got == text.replace("fit.k .3g-->0<!--/rec-->", "fit.k .3g-->[5.92](record/data/confinement/summary.json)"
                                                           "<!--/rec-->")
    from jcfpm.reporting.citations import has_markers

    assert not has_markers("only `<!--rec a b-->` in code\n")


def test_an_unclosed_marker_is_an_error_not_the_next_markers_text(record, tmp_path):
    page = tmp_path / "docs" / "p.md"
    text = "a <!--rec confinement/summary.json fit.k-->1 and <!--rec confinement/summary.json fit.k .2f-->2<!--/rec-->\n"
    with pytest.raises(InputError, match="has no <!--/rec-->"):
        fill(text, page, record)


def test_a_rewrapped_marker_a_signed_format_and_tilde_fences(record, tmp_path):
    page = tmp_path / "docs" / "p.md"
    text = ("k <!--rec confinement/summary.json fit.k +.2f-->[5.92](x)\n<!--/rec-->\n"
            "~~~\n<!--rec nothing.csv a-->example<!--/rec-->\n~~~\n")
    got = fill(text, page, record)
    assert "fit.k +.2f-->[+5.92](record/data/confinement/summary.json)<!--/rec-->" in got
    assert "<!--rec nothing.csv a-->example<!--/rec-->" in got  # in a fence: an example, left alone


def test_a_missing_value_is_no_number_to_quote(record, tmp_path):
    (record / "data" / "confinement" / "summary.json").write_text(json.dumps(dict(fit=dict(k=None), r=[float("nan")])))
    for field in ("fit.k", "r.0"):
        with pytest.raises(InputError, match=f"'{field}' is .* in the record: no number to quote"):
            fill(f"<!--rec confinement/summary.json {field}-->1<!--/rec-->", tmp_path / "docs" / "p.md", record)


def test_find_gives_the_markers_whose_value_shows_as_the_number_and_each_fills_to_it(record, tmp_path, capsys):
    from jcfpm.reporting.citations import find, main

    got = find(record, "12.95")
    assert got == ["tables/table_5_1.csv quantity=ucs jcfpm_mean MPa .2f"]
    assert find(record, "16.1") == ["tables/size_convergence.csv radius=0.00025 ucs MPa .1f"]  # a numeric key
    assert "confinement/summary.json fit.k 1 .2f" in find(record, "5.92")
    page = tmp_path / "docs" / "p.md"
    for number in ("12.95", "16.1", "5.92", "6.6"):
        for spec in find(record, number):
            assert f"-->[{number}](" in fill(f"<!--rec {spec}-->x<!--/rec-->", page, record), spec
    assert main(["find", str(record), "12.95", "99.99"]) == 0
    out = capsys.readouterr().out
    assert "<!--rec tables/table_5_1.csv quantity=ucs jcfpm_mean MPa .2f-->12.95<!--/rec-->" in out
    assert "99.99: no value of the record shows as this" in out
