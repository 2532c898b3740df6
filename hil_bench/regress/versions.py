"""One version of the software under test: its ST sources, ``params.yaml`` and ``tags.yaml``.

A version is named on the command line as one of:

- ``git:REV``: a revision of this repository, read with ``git show`` and ``git ls-tree``
  (the work tree is not touched): its ``plc/st/*.st``, ``plc/params.yaml`` and
  ``plc/tags.yaml``;
- a checkout of this repository (a folder holding ``plc/st``, such as ``.``): the same three
  from its files;
- an ST folder (``*.st``), with its own ``params.yaml`` and ``tags.yaml`` if it holds them;
- a PLCopen XML project (one ST file per object), with ``params.yaml`` and ``tags.yaml``
  beside it if there are.

A folder or project without its own ``params.yaml`` or ``tags.yaml`` takes the bench's
(``plc/params.yaml``, ``plc/tags.yaml``). Where a version has its own ``params.yaml`` (a
revision, a checkout, a folder holding one), its ``GVL_PAR.st`` is written from it as
``python -m plc.gvl_par`` does, so that a change to the parameters alone is a change to the
program; an ST folder or project without one runs its ``GVL_PAR.st`` as given (what a PLC
holds after its parameters were changed online).

The version is written to ``OUT/versions/<digest>/`` (``st/``, ``params.yaml``,
``tags.yaml``): the same software lands in the same folder, whatever named it.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from dpkit.yamlfile import ParameterError
from plc.param_schema import PARAMS_FILE
from plc.tags import TAGS_FILE

REPO = Path(__file__).resolve().parents[2]
"""This repository, whose history ``git:REV`` reads."""
GIT_PREFIX = "git:"
ST_IN_REPO = "plc/st"
PARAMS_IN_REPO = "plc/params.yaml"
TAGS_IN_REPO = "plc/tags.yaml"
GVL_PAR = "GVL_PAR.st"
DIGEST_HEX = 16
"""Hex digits of a version's digest in its folder name."""


@dataclass(frozen=True)
class Version:
    """One version, written out.

    Attributes
    ----------
    spec : str
        As the command line named it.
    folder : Path
        ``OUT/versions/<digest>``: ``st/``, ``params.yaml``, ``tags.yaml``.
    digest : str
        SHA-256 (hex) of every file of the version, by name.
    st : dict
        ST file name to its text, as the version runs it.
    params_text, tags_text : str
        Its ``params.yaml`` and ``tags.yaml``.
    origin : str
        Where its ST files came from, as a message names them (``git:REV:plc/st``, a
        folder, a PLCopen file, whose objects sit on its lines).
    notes : list of str
        What the reader should know of how it was read (a GVL_PAR.st written anew).
    """

    spec: str
    folder: Path
    digest: str
    st: dict[str, str]
    params_text: str
    tags_text: str
    origin: str
    notes: list[str] = field(default_factory=list)

    @property
    def st_dir(self) -> Path:
        return self.folder / "st"

    @property
    def params(self) -> Path:
        return self.folder / "params.yaml"

    @property
    def tags(self) -> Path:
        return self.folder / "tags.yaml"


def _git(*args: str) -> bytes:
    run = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, check=False)
    if run.returncode != 0:
        said = run.stderr.decode(errors="replace").strip().splitlines()
        raise ParameterError(said[-1] if said else f"git {' '.join(args)} failed")
    return run.stdout


def _from_git(spec: str) -> tuple[dict[str, str], str | None, str | None]:
    rev = spec[len(GIT_PREFIX) :]
    try:
        commit = _git("rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}").decode().strip()
    except ParameterError:
        raise ParameterError(f"{spec}: no such revision in {REPO}") from None
    names = _git("ls-tree", "--name-only", commit, f"{ST_IN_REPO}/").decode().splitlines()
    files = [n for n in names if n.endswith(".st")]
    if not files:
        raise ParameterError(f"{spec}: revision {commit[:12]} has no {ST_IN_REPO}/*.st")
    st = {Path(n).name: _git("show", f"{commit}:{n}").decode("utf-8") for n in files}

    def text(path: str) -> str:
        return _git("show", f"{commit}:{path}").decode("utf-8")

    return st, text(PARAMS_IN_REPO), text(TAGS_IN_REPO)


def _read_st(folder: Path) -> dict[str, str]:
    files = sorted(folder.glob("*.st"))
    if not files:
        raise ParameterError(f"{folder}: no ST files (*.st) there")
    return {f.name: f.read_text(encoding="utf-8-sig") for f in files}


def _own(path: Path) -> str | None:
    return path.read_text(encoding="utf-8") if path.is_file() else None


def _from_path(spec: str) -> tuple[dict[str, str], str | None, str | None]:
    path = Path(spec)
    if path.is_dir() and (path / ST_IN_REPO).is_dir():  # a checkout of this repository
        return (_read_st(path / ST_IN_REPO), _own(path / PARAMS_IN_REPO),
                _own(path / TAGS_IN_REPO))  # fmt: skip
    if path.is_dir():
        return _read_st(path), _own(path / "params.yaml"), _own(path / "tags.yaml")
    if path.is_file() and path.suffix.lower() == ".xml":
        from plc.softplc import StError
        from plc.softplc.plcopen_import import read_objects

        try:
            objects = read_objects(path, padded=True)
        except StError as exc:
            raise ParameterError(str(exc)) from None
        st = {f"{o.name}.st": o.text for o in objects}
        return st, _own(path.parent / "params.yaml"), _own(path.parent / "tags.yaml")
    raise ParameterError(
        f"{spec}: not a version (expected git:REV, a checkout holding {ST_IN_REPO}, an ST "
        "folder or a PLCopen .xml file)"
    )


def _render_gvl_par(params: Path, where: str) -> str:
    """GVL_PAR.st from the parameter file ``params`` (errors name ``where`` for it)."""
    from plc.gvl_par import render
    from plc.reference.params import load_parameters

    try:
        return render(load_parameters(params))
    except ParameterError as exc:
        raise ParameterError(str(exc).replace(str(params), where)) from None


def digest_of(files: dict[str, str]) -> str:
    """SHA-256 (hex) of ``files`` (name to text), names and texts together."""
    sha = hashlib.sha256()
    for name in sorted(files):
        sha.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    return sha.hexdigest()


def read_version(spec: str, out: Path) -> Version:
    """Read the version ``spec`` names and write it to ``out/versions/<digest>``.

    Raises
    ------
    ParameterError
        Naming ``spec`` (and the file and line) when it names no version, or its
        ``params.yaml`` is refused by the parameter schema.
    """
    if spec.startswith(GIT_PREFIX):
        st, params, tags = _from_git(spec)
        params_where, origin = f"{spec}:{PARAMS_IN_REPO}", f"{spec}:{ST_IN_REPO}"
    else:
        st, params, tags = _from_path(spec)
        checkout = Path(spec).is_dir() and (Path(spec) / ST_IN_REPO).is_dir()
        home = Path(spec) / "plc" if checkout else Path(spec)
        params_where = str((home if home.is_dir() else home.parent) / "params.yaml")
        origin = str(Path(spec) / ST_IN_REPO) if checkout else spec
    notes = []
    own_params = params is not None
    if params is None:
        params = PARAMS_FILE.read_text(encoding="utf-8")
        notes.append("no params.yaml of its own: the bench's plc/params.yaml is recorded, and "
                     "its GVL_PAR.st runs as given")  # fmt: skip
    if tags is None:
        tags = TAGS_FILE.read_text(encoding="utf-8")
        notes.append("no tags.yaml of its own: the bench's plc/tags.yaml")
    rendered = None
    if own_params:
        with tempfile.TemporaryDirectory() as scratch:
            path = Path(scratch) / "params.yaml"
            path.write_text(params, encoding="utf-8")
            try:
                rendered = _render_gvl_par(path, params_where)
            except ParameterError as exc:
                if not spec.startswith(GIT_PREFIX):  # the user's own file: theirs to mend
                    raise
                notes.append(f"its params.yaml does not fit today's parameter schema ({exc}): "
                             f"its {GVL_PAR} runs as given")  # fmt: skip
    if rendered is not None and st.get(GVL_PAR) != rendered:
        notes.append(f"{GVL_PAR} written from its params.yaml (the one it had differs)")
        st[GVL_PAR] = rendered
    files = {**{f"st/{n}": t for n, t in st.items()}, "params.yaml": params, "tags.yaml": tags}
    digest = digest_of(files)
    folder = Path(out) / "versions" / digest[:DIGEST_HEX]
    if not folder.is_dir():
        _write(folder, files)
    return Version(spec, folder, digest, st, params, tags, origin, notes)


def _write(folder: Path, files: dict[str, str]) -> None:
    """Write ``files`` into ``folder`` whole or not at all (a scratch folder, then renamed)."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    scratch = Path(tempfile.mkdtemp(dir=folder.parent, prefix=".partial-"))
    try:
        for name, text in files.items():
            (scratch / name).parent.mkdir(parents=True, exist_ok=True)
            (scratch / name).write_text(text, encoding="utf-8")
        os.replace(scratch, folder)
    except OSError:
        shutil.rmtree(scratch, ignore_errors=True)
        if not folder.is_dir():  # not another process that wrote the same version first
            raise
