"""The report's documents: verdicts, number cells that do not break, HTML kept inert in the Markdown."""

from studies.study.report_model import Claim, Paragraph, SectionResult, Table
from studies.study.report_writer import write_report


def _write(tmp_path, claims, blocks=()):
    section = SectionResult(name="s", title="Section", blocks=tuple(blocks), claims=tuple(claims))
    write_report(tmp_path, title="T", preamble=[Paragraph("p")], sections=[section], results={})
    return (tmp_path / "report.md").read_text(), (tmp_path / "report.html").read_text()


def test_headline_counts_held_failed_and_unevaluated_claims(tmp_path):
    claims = [Claim("a", "Sec. 1", "A.", {}, True, "1 < 2"), Claim("b", "Sec. 2", "B.", {}, False, "3 > 2"),
              Claim("c", "Sec. 3", "C.", {}, None, "not evaluated: no role")]
    markdown, page = _write(tmp_path, claims)
    assert "**1 of 3 claims hold**; not holding: b; not evaluated: c." in markdown
    assert "<td class='skipped'>not evaluated</td>" in page and "<td class='fails'>does not hold</td>" in page


def test_number_cells_never_break_mid_digit(tmp_path):
    # At 800 px a long number in a cell that may wrap anywhere reads "0.0003102/79": number cells do not wrap.
    _, page = _write(tmp_path, [], [Table(headers=("x", "y"), rows=(("a long label", 0.000310279),))])
    assert "<td class='num'>0.000310279</td>" in page
    assert "td.num{overflow-wrap:normal;white-space:nowrap}" in page


def test_markdown_keeps_html_inert(tmp_path):
    markdown, _ = _write(tmp_path, [], [Paragraph("a <b>bold</b> & more")])
    assert "a &lt;b&gt;bold&lt;/b&gt; &amp; more" in markdown
