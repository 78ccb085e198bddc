"""The paper's experiments as data: specs -> trials -> tidy records -> tables, figures, verdicts."""

from petropath.experiments.report import run_experiments, write_docs
from petropath.experiments.spec import EXPERIMENTS, RunConfig, paper_trials

__all__ = ["EXPERIMENTS", "RunConfig", "paper_trials", "run_experiments", "write_docs"]
