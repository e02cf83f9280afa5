"""Parameter studies: grids of conditions x roughness samples, executors, resumable store."""

from tivbi.study.execute import EXECUTORS, RunStore, condition_rows, run_study
from tivbi.study.spec import Study, Task, load_study, study_names

__all__ = ["Study", "Task", "load_study", "study_names", "run_study", "RunStore", "condition_rows", "EXECUTORS"]
