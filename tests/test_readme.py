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
