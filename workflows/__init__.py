"""Workflow layer: scenes, stage runner with caching, analysis, benchmarks and reports."""
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
