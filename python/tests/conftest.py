"""Shared fixtures: where the repository, the CLI and a scratch folder are (set by CTest)."""

import os
import pathlib

import pytest

REPO = pathlib.Path(os.environ.get("MANIKIN_REPO", pathlib.Path(__file__).resolve().parents[2]))


@pytest.fixture
def repo() -> pathlib.Path:
    return REPO


@pytest.fixture
def example(repo):
    def path(rel: str) -> str:
        return str(repo / "examples" / rel)

    return path


@pytest.fixture
def cli() -> str:
    path = os.environ.get("MANIKIN_CLI")
    if not path:
        for build in ("build", "build-py"):
            candidate = REPO / build / "bin" / "manikin"
            if candidate.exists():
                path = str(candidate)
                break
    if not path or not os.path.exists(path):
        pytest.fail("the manikin CLI is needed (MANIKIN_CLI, or build/bin/manikin)")
    return path
