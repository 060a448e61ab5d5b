"""A teacher's own presets: ``--presets-dir`` adds the files that load and reports the others
by file and field (in the terminal and in every tab), and "Open preset file" loads one file
into one tab, validated the same way."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import viser

from scenes.presets import (
    PRESETS_DIR,
    UPLOAD_LIMIT,
    PresetError,
    load_presets,
    load_teacher_presets,
    preset_from_upload,
)
from scenes.session import Session, _Upload
from tests.conftest import app_stderr, start_app, stop_app
from tests.test_session import FakeClient
from tests.test_session import server as server  # noqa: F401 - the module's viser server

BUILTIN = load_presets()
CUBE = (PRESETS_DIR / "example-8.2.1c.toml").read_text(encoding="utf-8")


def _renamed(new_id: str, text: str = CUBE) -> str:
    """The built-in cube file with another id and title, and no short menu title (the menu
    shows the title then)."""
    return text.replace('id = "example-8.2.1c"', f'id = "{new_id}"').replace(
        'title = "Cube: the compatible motion"', 'title = "My cube"').replace(
        'menu = "Cube, compatible motion"\n', "")


@pytest.fixture
def teacher_dir(tmp_path: Path) -> Path:
    (tmp_path / "my-cube.toml").write_text(_renamed("my-cube"), encoding="utf-8")
    (tmp_path / "two-points.toml").write_text(_renamed("two-points").replace(
        'points = [["0", "0", "0"], ["0", "1", "0"], ["0", "1", "1"]]',
        'points = [["0", "0", "0"], ["0", "1", "0"]]'), encoding="utf-8")
    (tmp_path / "example-8.2.1c.toml").write_text(CUBE, encoding="utf-8")  # a built-in's id
    (tmp_path / "broken.toml").write_text("id = [unclosed", encoding="utf-8")
    return tmp_path


def test_good_files_load_and_each_bad_one_is_named_by_file_and_field(teacher_dir: Path) -> None:
    found, errors = load_teacher_presets(teacher_dir, BUILTIN)
    assert list(found) == ["my-cube"] and found["my-cube"].title == "My cube"
    assert found["my-cube"].menu == "My cube"
    by_file = {e.file: e for e in errors}
    assert set(by_file) == {"two-points.toml", "example-8.2.1c.toml", "broken.toml"}
    assert by_file["two-points.toml"].field.startswith("data")
    assert by_file["example-8.2.1c.toml"].field == "id"
    assert "TOML syntax error" in str(by_file["broken.toml"])


def test_the_app_reports_bad_files_in_the_terminal_and_serves_the_good_ones(
        teacher_dir: Path) -> None:
    proc, url = start_app("--presets-dir", str(teacher_dir), "--preset", "my-cube")
    try:
        import urllib.request

        assert urllib.request.urlopen(url, timeout=30).status == 200
    finally:
        stop_app(proc)
    err = app_stderr(proc)
    assert "preset file skipped: two-points.toml: data" in err
    assert "preset file skipped: broken.toml: TOML syntax error" in err
    assert "Traceback" not in err


def test_every_tab_lists_the_files_that_did_not_load(server: viser.ViserServer,
                                                     teacher_dir: Path) -> None:
    found, errors = load_teacher_presets(teacher_dir, BUILTIN)
    server.scene.reset()
    server.gui.reset()
    s = Session(FakeClient(server), {**BUILTIN, **found}, "my-cube",  # type: ignore[arg-type]
                preset_notes=[str(e) for e in errors])
    try:
        assert s.state.preset_id == "my-cube"
        notes = s.preset_notes.content
        assert "two-points.toml" in notes and "broken.toml" in notes and "⚠" in notes
    finally:
        s.close()


def _upload(s: Session, name: str, content: bytes) -> None:
    s._put(("upload",), _Upload(name, content))
    assert s.wait_idle()


def test_an_uploaded_file_opens_in_this_tab_only(server: viser.ViserServer) -> None:
    server.scene.reset()
    server.gui.reset()
    s = Session(FakeClient(server), BUILTIN, "example-8.3.1")  # type: ignore[arg-type]
    try:
        _upload(s, "mine.toml", _renamed("mine").encode())
        assert s.state.preset_id == "mine" and "mine" in s.presets
        assert "mine" not in BUILTIN  # the other tabs' presets are untouched
        assert any("My cube" in o for o in s.panel.preset.options)
        assert np.allclose(s.state.array("velocities"), [[1, 1, 0], [0, 1, 1], [-1, 0, 1]])
        assert "✔ Opened mine.toml" in s.upload_status.content
    finally:
        s.close()


@pytest.mark.parametrize(("name", "content", "says"), [
    ("bad.toml", b"id = [unclosed", "TOML syntax error"),
    ("big.toml", b"#" * (UPLOAD_LIMIT + 1), "at most"),
    ("notes.txt", b"", "expected a .toml"),
    ("example-8.2.1c.toml", CUBE.encode(), "already has"),
    ("mesh.toml", _renamed("mesh").replace('shape = "cube"', 'shape = "mesh"\nfile = "x.stl"')
     .encode(), "mesh file cannot"),
    ("latin.toml", "id = 'é'".encode("latin-1"), "not UTF-8"),
])
def test_a_bad_upload_is_named_and_the_preset_on_screen_stays(
        server: viser.ViserServer, name: str, content: bytes, says: str) -> None:
    server.scene.reset()
    server.gui.reset()
    s = Session(FakeClient(server), BUILTIN, "example-8.3.1")  # type: ignore[arg-type]
    try:
        before = s.state
        _upload(s, name, content)
        assert s.state is before
        status = s.upload_status.content
        assert "⚠ Cannot open" in status and says in status, status
    finally:
        s.close()


def test_preset_from_upload_refuses_like_the_folder_loader() -> None:
    with pytest.raises(PresetError) as err:
        preset_from_upload("two.toml", _renamed("two").replace(
            'points = [["0", "0", "0"], ["0", "1", "0"], ["0", "1", "1"]]',
            'points = [["0", "0", "0"], ["0", "1", "0"]]').encode())
    assert err.value.file == "two.toml" and err.value.field.startswith("data")


def test_an_uploaded_exercise_is_typeset_by_a_worker_from_its_text() -> None:
    """The worker process has no file for an upload: the typeset job carries the file's name
    and text (it read the path "/uploaded/…" before, failed and left the parts in decimals)."""
    from scenes.exact_worker import typeset_preset
    from scenes.state import typeset_key

    text = (PRESETS_DIR / "exercise-8.1.toml").read_text(encoding="utf-8").replace(
        'id = "exercise-8.1"', 'id = "my-tetra"')
    preset = preset_from_upload("my-tetra.toml", text.encode("utf-8"))
    key = typeset_key(preset)
    assert key is not None and key[3:] == ("my-tetra.toml", text)
    typeset = typeset_preset(key)
    assert set(typeset.answers) == {part.label for part in preset.parts}
    assert "<math" in typeset.answers["a"]
