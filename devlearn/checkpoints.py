"""Learner checkpoints: atomic writes, and one clear error for a wrong or corrupt file."""

from __future__ import annotations

import os
import pickle
import tempfile
from pathlib import Path
from typing import Any

import torch

from devlearn.learner import Learner

FORMAT = "devlearn-checkpoint"
VERSION = 2  # 2: the abstraction's settings nested by concern, checkpoints loaded weights-only


def expect_shape(where: str, tensor, shape: tuple[int | None, ...]) -> None:
    """A checkpoint's tensor must have this shape (None: any size on that axis): one clear
    error, not a broadcasting failure deep inside the first step that reads it."""
    actual = tuple(getattr(tensor, "shape", ()))
    if len(actual) != len(shape) or any(want is not None and want != got for want, got in zip(shape, actual)):
        wanted = "[" + ", ".join("*" if want is None else str(want) for want in shape) + "]"
        raise ValueError(f"the checkpoint's {where} has shape {list(actual)}, expected {wanted}: another configuration")


def atomic_write(path: str | Path, write) -> None:
    """Call write(tmp_path) on a temporary file beside `path`, then rename it into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    handle, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(handle)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def save_checkpoint(path: str | Path, learner: Learner, extra: dict[str, Any] | None = None) -> None:
    payload = {
        "format": FORMAT,
        "version": VERSION,
        "agent": learner.name,
        "learner": learner.state_dict(),
        "extra": extra or {},
    }
    atomic_write(path, lambda tmp: torch.save(payload, tmp))


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint at {path}")
    try:
        # weights_only: tensors and plain data only, so a crafted file cannot run code here
        payload = torch.load(path, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError:
        raise ValueError(
            f"checkpoint {path} refused: it holds objects other than tensors and plain data (nothing in it was run)"
        ) from None
    except Exception as error:  # torch raises many kinds for a damaged file
        raise ValueError(
            f"checkpoint {path} is corrupt or not a devlearn checkpoint ({type(error).__name__})"
        ) from None
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not a devlearn checkpoint")
    if payload.get("version") != VERSION:
        raise ValueError(f"checkpoint {path} has format version {payload.get('version')}, this code reads {VERSION}")
    return payload


def load_learner_state(learner: Learner, path: str | Path) -> dict[str, Any]:
    """Load a checkpoint into `learner`; returns its `extra` dict."""
    payload = read_checkpoint(path)
    if payload["agent"] != learner.name and payload["agent"] not in learner.also_loads:
        raise ValueError(f"checkpoint {path} holds a {payload['agent']!r} learner, not {learner.name!r}")
    try:
        learner.load_state_dict(payload["learner"])
    except (RuntimeError, IndexError) as error:  # a tensor that fits no table here
        raise ValueError(
            f"checkpoint {path} does not fit agent {learner.name!r}: {str(error).splitlines()[0]}"
        ) from None
    return payload["extra"]
