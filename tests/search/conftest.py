import sys
from pathlib import Path

# tests/search: optimum_cases; tests/planners: nm_cases, mixed_cases (shared hand cases),
# for every test below tests/search however it is selected
sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parent.parent / "planners"))
