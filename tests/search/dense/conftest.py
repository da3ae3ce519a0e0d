import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent.parent))  # tests/search: optimum_cases
sys.path.insert(0, str(Path(__file__).parents[2] / "planners"))  # tests/planners: mixed_cases
