"""Where the shipped data lives: models/ and scenarios/ at the repository root."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODELS_DIR = ROOT / "models"
SCENARIOS_DIR = ROOT / "scenarios"
MODEL_XML = MODELS_DIR / "torpedo.xml"
