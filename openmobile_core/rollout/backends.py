"""The seats of an episode from the client's role config: offline roles → the offline planner, noisy
learner and progress monitor (on the simulated phone only); model roles → the model policies."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

from openmobile_core.config import RolloutConfig
from openmobile_core.device.base import Device
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import ConfigError
from openmobile_core.llm.client import ModelClient
from openmobile_core.rollout.model_policy import ModelMonitor, ModelPolicy
from openmobile_core.rollout.offline import OfflineExpert, OfflineLearner, OfflineMonitor
from openmobile_core.rollout.planner import GoalOracle
from openmobile_core.rollout.policy import EpisodeTask
from openmobile_core.rollout.strategies import Seats, needed_seats


def seat_seed(task: EpisodeTask, strategy: str, round: int, seat: str) -> int:
    """A seat's own seed: the same for every play of the episode, different per seat."""
    digest = hashlib.sha256(f"{task.seed}:{task.task_id}:{strategy}:{round}:{seat}".encode()).digest()
    return int.from_bytes(digest[:8], "big")


def learner_error_rate(config: RolloutConfig) -> float:
    """ε of the offline learner in this round: self-evolution's retrained learner errs less."""
    return config.learner_error_rate * config.learner_error_decay**config.round


@dataclass(frozen=True, slots=True)
class EpisodeBackends:
    """What one episode plays with: how to build its seats (once per play) and its ground truth."""

    client: ModelClient
    device: Device
    task: EpisodeTask
    config: RolloutConfig
    oracle: GoalOracle | None  # the planner's distance to the goal (simulated phone, valid goal)

    def distance(self, device: Device) -> int | None:
        return self.oracle.distance(device) if self.oracle is not None else None

    def seats(self) -> Seats:
        strategy, cfg = self.config.strategy, self.config
        wanted = needed_seats(strategy)
        expert = learner = monitor = None
        if "expert" in wanted:
            if self.client.is_offline("expert"):
                sim = self._sim("expert")  # first: the real-device mistake is the likelier one
                expert = OfflineExpert(
                    self._oracle("expert"),
                    sim,
                    seat_seed(self.task, strategy, cfg.round, "expert"),
                    cfg.expert_error_rate,
                )
            else:
                expert = ModelPolicy(self.client, "expert", "expert")
        if "learner" in wanted:
            if self.client.is_offline("learner"):
                sim = self._sim("learner")
                learner = OfflineLearner(
                    self._oracle("learner"),
                    sim,
                    seat_seed(self.task, strategy, cfg.round, "learner"),
                    learner_error_rate(cfg),
                )
            else:
                learner = ModelPolicy(self.client, "learner", "learner")
        if "monitor" in wanted:
            monitor = OfflineMonitor() if self.client.is_offline("monitor") else ModelMonitor(self.client)
        return Seats(expert=expert, learner=learner, monitor=monitor)

    def _sim(self, role: str) -> SimDevice:
        if not isinstance(self.device, SimDevice):
            raise ConfigError(
                f"the offline {role} plans on the simulated phone, but device {self.device.serial} is a real "
                f"one: set models.{role}.model to a model (or roll out on sim devices)"
            )
        return self.device

    def _oracle(self, role: str) -> GoalOracle:
        if self.oracle is None:
            raise ConfigError(
                f"the offline {role} plans toward the task's goal checks, but task {self.task.task_id} has "
                f"none the simulated phone can check (goal {self.task.goal.status}): set models.{role}.model"
            )
        return self.oracle


def episode_backends(
    client: ModelClient, device: Device, task: EpisodeTask, config: RolloutConfig
) -> EpisodeBackends:
    oracle = None
    if isinstance(device, SimDevice) and task.goal.status == "valid":
        candidate = GoalOracle(task, budget=config.planner_budget)
        oracle = candidate if candidate.supports(device) else None
    return EpisodeBackends(client, device, task, config, oracle)
