"""Objects: the training cube, the paper's four unseen objects, household objects, and
any object a user describes in a file.

Every object is a TOML file (``safegrasp/objects/*.toml``; a name such as ``"cube"``
is the file of that name there, a path is any other file) describing a body built in
code from PyBullet primitives, or a URDF whose collision geometry is used as given.
Nothing is downloaded. Primitive compounds keep save/restore deterministic, unlike
V-HACD meshes.

Sizes are full extents in metres along the object's own (x, y, z) axes; the
object's frame sits at the centre of its bounding box, z up when it stands on the
table. A file's keys::

    name = "mug"
    shape = "box" | "cylinder" | "cup" | "compound" | "urdf"
    size = [x, y, z]        # m, full extents (a cylinder's x and y: its diameter)
    mass = 0.2              # kg
    friction = 0.6          # lateral, against the finger pads' 1.0
    color = [r, g, b, a]    # optional
    handle_size = [out, thick, high]   # cup: the handle along +x, m
    parts = [{shape = "cylinder", size = [...], position = [x, y, z]}, ...]   # compound
    urdf = "file.urdf"      # urdf: relative to the TOML file; mass and friction override

A compound's first part is its body, the part to grasp; the others hang on it
(their masses in proportion to their volumes).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from safegrasp.files import read_toml

FINGER_GAP_OPEN = 0.071
"""Gap between the open fingers' collision hulls, m, measured from their AABBs.

The real Panda opens 8 cm between its pads; the convex collision hulls of
``pybullet_data``'s fingers leave 7.1 cm. Object widths are chosen against this.
"""
GRASP_MARGIN = 0.008
"""Clearance (m) the open gripper needs beyond an object's width to close on it."""
SHAPES = ("box", "cylinder", "cup", "compound", "urdf")
PART_SHAPES = ("box", "cylinder", "sphere")
MAX_SIZE = 0.3
"""The largest extent (m) an object may have: the observation's size bounds."""
CATALOGUE_DIR = Path(__file__).resolve().parent.parent / "objects"
"""The shipped object files; an object's name is its file's stem here."""
PAPER_OBJECTS: tuple[str, ...] = ("cube", "tea_box", "teacup", "soap", "remote")
"""The paper's training cube and its four unseen objects (Figure 3)."""
HELD_OUT: tuple[str, ...] = (
    "mug",
    "spice_jar",
    "flip_phone",
    "sponge",
    "marker",
    "small_bottle",
    "apple",
    "pill_bottle",
    "juice_box",
    "glue_stick",
    "salt_shaker",
)
"""Household objects kept out of all training and tuning, to test transfer on."""


@dataclass(frozen=True)
class Part:
    """One primitive of a compound object, posed in the object's frame."""

    shape: str
    size: tuple[float, float, float]
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def volume(self) -> float:
        x, y, z = self.size
        if self.shape == "box":
            return x * y * z
        if self.shape == "cylinder":
            return math.pi * (x / 2) ** 2 * z
        return 4 / 3 * math.pi * (x / 2) ** 3


@dataclass(frozen=True)
class ObjectSpec:
    """One object: what the env builds and the grasp reads.

    ``shape`` is ``"box"`` (``size`` = full extents x, y, z), ``"cylinder"`` (diameter,
    diameter, height), ``"cup"`` (a cylinder with a handle of ``handle_size`` along
    +x), ``"compound"`` (``parts``; ``size`` their bounding box) or ``"urdf"``.
    """

    name: str
    shape: str
    size: tuple[float, float, float]
    mass: float
    """kg"""
    friction: float
    """Lateral friction coefficient (PyBullet multiplies it with the finger pads' 1.0)."""
    color: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0)
    handle_size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Handle extents (out from the body along x, thickness along y, height), m."""
    handle_mass: float = 0.0
    """kg, part of ``mass``."""
    parts: tuple[Part, ...] = field(default=())
    urdf: str = ""
    """A URDF's absolute path (``shape = "urdf"``)."""

    def __post_init__(self) -> None:
        where = f"object {self.name!r}"
        if self.shape not in SHAPES:
            raise ValueError(f"{where}: shape={self.shape!r}; allowed: {list(SHAPES)}")
        if len(self.size) != 3 or not all(0 < v <= MAX_SIZE for v in self.size):
            raise ValueError(
                f"{where}: size={list(self.size)!r} must be three extents in (0, {MAX_SIZE}] m"
            )
        if not self.mass > 0:
            raise ValueError(f"{where}: mass={self.mass!r} must be > 0 kg")
        if not self.friction > 0:
            raise ValueError(f"{where}: friction={self.friction!r} must be > 0")
        if self.shape == "cylinder" and not math.isclose(self.size[0], self.size[1]):
            raise ValueError(
                f"{where}: a cylinder's size x and y are its diameter; got {list(self.size)!r}"
            )
        if self.shape == "cup" and not (
            all(v > 0 for v in self.handle_size) and 0 <= self.handle_mass < self.mass
        ):
            raise ValueError(
                f"{where}: a cup needs handle_size=[out, thick, high] > 0 m (got "
                f"{list(self.handle_size)!r}) and a handle_mass below its mass"
            )
        if self.shape == "compound":
            if not self.parts:
                raise ValueError(
                    f"{where}: a compound needs parts = [{{shape, size, position}}, ...]"
                )
            for part in self.parts:
                if part.shape not in PART_SHAPES:
                    raise ValueError(
                        f"{where}: part shape={part.shape!r}; allowed: {list(PART_SHAPES)}"
                    )
                if len(part.size) != 3 or min(part.size) <= 0:
                    raise ValueError(f"{where}: part size={list(part.size)!r} must be > 0 m")
        if not self.fits_gripper():
            raise ValueError(
                f"{where}: its narrowest side is {self.graspable_width * 100:.1f} cm; the open "
                f"gripper closes on at most {(FINGER_GAP_OPEN - GRASP_MARGIN) * 100:.1f} cm"
            )

    @property
    def height(self) -> float:
        """Height of the object standing on the table, m."""
        return self.size[2]

    @property
    def centre_height(self) -> float:
        """Height of the body's centre (the base's origin) above the object's bottom, m."""
        if self.shape == "compound":
            return self.size[2] / 2 + self.parts[0].position[2]
        return self.size[2] / 2

    @property
    def body(self) -> tuple[str, tuple[float, float, float]]:
        """The shape and size of the part to grasp."""
        if self.shape == "compound":
            return self.parts[0].shape, self.parts[0].size
        return ("cylinder" if self.shape == "cup" else self.shape), self.size

    @property
    def graspable_width(self) -> float:
        """Narrowest horizontal width across the body that the fingers can close on, m."""
        size = self.body[1]
        return min(size[0], size[1])

    def fits_gripper(self) -> bool:
        """True if the open Panda gripper (7.1 cm between its hulls) fits around the body's narrowest side."""
        return self.graspable_width + GRASP_MARGIN <= FINGER_GAP_OPEN


def _vec(value, n: int, key: str, where: str) -> tuple[float, ...]:
    try:
        out = tuple(float(v) for v in value)
    except TypeError:
        raise ValueError(f"{where}: {key}={value!r} must be a list of {n} numbers") from None
    if len(out) != n:
        raise ValueError(f"{where}: {key}={list(value)!r} must be a list of {n} numbers")
    return out


def read_object(path: str | Path) -> ObjectSpec:
    """The object a TOML file describes (see the module); a bad file is a clear error."""
    path = Path(path)
    data = read_toml(path, "object file")
    where = f"object file {path}"
    keys = {"name", "shape", "size", "mass", "friction", "color", "handle_size", "handle_mass"}
    keys |= {"parts", "urdf"}
    unknown = sorted(set(data) - keys)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {unknown}; allowed: {sorted(keys)}")
    shape = data.get("shape")
    required = (
        ("name", "shape") if shape == "urdf" else ("name", "shape", "size", "mass", "friction")
    )
    missing = [k for k in required if k not in data]
    if missing:
        raise ValueError(f"{where}: missing key(s) {missing}")
    kw: dict = {"name": str(data["name"]), "shape": shape}
    if "color" in data:
        kw["color"] = _vec(data["color"], 4, "color", where)
    if "handle_size" in data:
        kw["handle_size"] = _vec(data["handle_size"], 3, "handle_size", where)
        kw["handle_mass"] = float(data.get("handle_mass", 0.1 * float(data.get("mass", 0))))
    if shape == "compound":
        parts = data.get("parts", [])
        kw["parts"] = tuple(
            Part(
                str(p.get("shape")),
                _vec(p.get("size", ()), 3, "part size", where),
                _vec(p.get("position", (0, 0, 0)), 3, "part position", where),
            )
            for p in parts
        )
    if shape == "urdf":
        urdf = (path.parent / str(data.get("urdf", ""))).resolve()
        if "urdf" not in data or not urdf.is_file():
            raise ValueError(f"{where}: urdf={data.get('urdf')!r} names no file ({urdf})")
        size, mass, friction = urdf_properties(str(urdf))
        kw.update(urdf=str(urdf), size=size, mass=mass, friction=friction)
    if "size" in data:  # given, or a URDF's overridden
        kw["size"] = _vec(data["size"], 3, "size", where)
    kw.update({key: float(data[key]) for key in ("mass", "friction") if key in data})
    return ObjectSpec(**kw)


def object_toml(spec: ObjectSpec) -> str:
    """The object file of a box, cylinder or cup ``spec``: :func:`read_object` reads it
    back as ``spec``."""
    if spec.shape not in ("box", "cylinder", "cup"):
        raise ValueError(f"object {spec.name!r}: shape={spec.shape!r} has no object file")

    def vec(values) -> str:
        return "[" + ", ".join(repr(float(v)) for v in values) + "]"

    lines = [
        f"name = {json.dumps(spec.name)}",
        f"shape = {json.dumps(spec.shape)}",
        f"size = {vec(spec.size)}",
        f"mass = {float(spec.mass)!r}",
        f"friction = {float(spec.friction)!r}",
        f"color = {vec(spec.color)}",
    ]
    if spec.shape == "cup":
        lines += [f"handle_size = {vec(spec.handle_size)}", f"handle_mass = {spec.handle_mass!r}"]
    return "\n".join(lines) + "\n"


def urdf_properties(path: str) -> tuple[tuple[float, float, float], float, float]:
    """A URDF's extents (its AABB at rest), total mass and base friction, read in a
    PyBullet client of its own; a broken file is a clear error."""
    import pybullet as p

    client = p.connect(p.DIRECT)
    try:
        try:
            body = p.loadURDF(path, physicsClientId=client)
        except p.error as exc:
            raise ValueError(f"URDF {path} does not load: {exc}") from None
        links = range(-1, p.getNumJoints(body, physicsClientId=client))
        boxes = [p.getAABB(body, link, physicsClientId=client) for link in links]
        lo, hi = np.min([b[0] for b in boxes], axis=0), np.max([b[1] for b in boxes], axis=0)
        mass = sum(p.getDynamicsInfo(body, link, physicsClientId=client)[0] for link in links)
        friction = p.getDynamicsInfo(body, -1, physicsClientId=client)[1]
    finally:
        p.disconnect(client)
    return tuple(float(v) for v in hi - lo), float(mass), float(friction)


@lru_cache(maxsize=256)
def _cached(path: str, mtime: float) -> ObjectSpec:
    return read_object(path)


def get_spec(name: str) -> ObjectSpec:
    """The object called ``name`` (a shipped file's stem) or described by the file at
    path ``name`` (ends in ``.toml``); a clear error lists the shipped names."""
    path = Path(name) if str(name).endswith(".toml") else CATALOGUE_DIR / f"{name}.toml"
    if not path.is_file():
        if str(name).endswith(".toml"):
            raise ValueError(f"object file {name} does not exist")
        raise ValueError(
            f"unknown object {name!r}; choose one of {list(OBJECT_NAMES + HELD_OUT)} or give "
            "the path of an object file (.toml)"
        )
    return _cached(str(path.resolve()), path.stat().st_mtime)


OBJECT_NAMES: tuple[str, ...] = PAPER_OBJECTS
UNSEEN_OBJECTS: tuple[str, ...] = PAPER_OBJECTS[1:]
CATALOGUE: dict[str, ObjectSpec] = {}
"""Filled lazily by :func:`catalogue`."""


def catalogue() -> dict[str, ObjectSpec]:
    """Every shipped object by name."""
    if not CATALOGUE:
        CATALOGUE.update({p.stem: get_spec(p.stem) for p in sorted(CATALOGUE_DIR.glob("*.toml"))})
    return CATALOGUE
