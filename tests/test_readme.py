"""The README's Python example runs as written."""

import re
from pathlib import Path

README = Path(__file__).resolve().parent.parent / "README.md"


def test_readme_python_example_runs(gl):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "README.md has no python example"
    for code in blocks:
        namespace = {}
        exec(compile(code, str(README), "exec"), namespace)
    assert namespace["frame"].shape == (480, 480, 3)
    assert namespace["obs"].shape == (4,)  # [x, y, ẋ, ẏ]
    namespace["env"].close()
    namespace["vec"].close()


RESULTS = README.parent / "docs" / "results.md"
# italics that name no item: the paper's title and the term the README defines
NOT_REFERENCES = {"Learning the Combinatorial Structure of Demonstrated Behaviors with "
                  "Inverse Feedback Control", "oracle"}


def _prose(text):
    """The text without code blocks and code spans, its whitespace folded."""
    text = re.sub(r"```.*?```", "", text, flags=re.S)
    return re.sub(r"\s+", " ", re.sub(r"`[^`]*`", "", text))


def test_every_item_the_readme_and_results_name_in_italics_exists():
    """The README's Results names the items of docs/results.md in italics (*The fit*): each
    such name starts, at a word's end, a bold item ("- **The fit.**") or a heading of one of
    the two files."""
    texts = {path.name: path.read_text() for path in (README, RESULTS)}
    assert "](docs/results.md)" in texts["README.md"]
    names = []
    for text in texts.values():
        code_free = re.sub(r"```.*?```", "", text, flags=re.S)
        names += [re.sub(r"\s+", " ", name) for name in
                  re.findall(r"^\s*- \*\*(.+?)\*\*", code_free, flags=re.M | re.S)
                  + re.findall(r"^#+ (.+)$", code_free, flags=re.M)]
    for file, text in texts.items():
        references = re.findall(r"(?<![*\w])\*([^*\s][^*]*?)\*(?![*\w])", _prose(text))
        assert len(references) > 10, file
        missing = sorted({ref for ref in references if ref not in NOT_REFERENCES
                          and not any(re.match(re.escape(ref) + r"(?![\w'])", name)
                                      for name in names)})
        assert not missing, f"{file} names items that neither file has: {missing}"
