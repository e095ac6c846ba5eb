"""The built-in nodes: BehaviorTree.CPP v4's controls, decorators and actions, and Nav2's recovery idioms.

Each node type lives in its own module, documented with an XML usage example, and declares its ports as
py_trees port information. :data:`BUILTIN_NODES` lists them all for the registry.
"""

from __future__ import annotations

from dream_bt.nodes.actions import AlwaysFailure, AlwaysSuccess
from dream_bt.nodes.base import BTNode
from dream_bt.nodes.delay import Delay
from dream_bt.nodes.fallback import Fallback
from dream_bt.nodes.force import ForceFailure, ForceSuccess
from dream_bt.nodes.if_then_else import IfThenElse
from dream_bt.nodes.inverter import Inverter
from dream_bt.nodes.keep_running_until_failure import KeepRunningUntilFailure
from dream_bt.nodes.parallel import Parallel
from dream_bt.nodes.parallel_all import ParallelAll
from dream_bt.nodes.pipeline_sequence import PipelineSequence
from dream_bt.nodes.precondition import Precondition
from dream_bt.nodes.rate_controller import RateController
from dream_bt.nodes.reactive_fallback import ReactiveFallback
from dream_bt.nodes.reactive_sequence import ReactiveSequence
from dream_bt.nodes.recovery_node import RecoveryNode
from dream_bt.nodes.repeat import Repeat
from dream_bt.nodes.retry import RetryUntilSuccessful
from dream_bt.nodes.round_robin import RoundRobin
from dream_bt.nodes.run_once import RunOnce
from dream_bt.nodes.script import Script, ScriptCondition
from dream_bt.nodes.scripted_status import ScriptedStatus
from dream_bt.nodes.sequence import Sequence
from dream_bt.nodes.sequence_with_memory import SequenceWithMemory
from dream_bt.nodes.set_blackboard import SetBlackboard, UnsetBlackboard
from dream_bt.nodes.sleep import Sleep
from dream_bt.nodes.subtree import SubTree
from dream_bt.nodes.timeout import Timeout
from dream_bt.nodes.while_do_else import WhileDoElse

BUILTIN_NODES: tuple[type[BTNode], ...] = (
    Sequence,
    SequenceWithMemory,
    ReactiveSequence,
    Fallback,
    ReactiveFallback,
    Parallel,
    ParallelAll,
    IfThenElse,
    WhileDoElse,
    PipelineSequence,
    RoundRobin,
    RecoveryNode,
    Inverter,
    ForceSuccess,
    ForceFailure,
    RetryUntilSuccessful,
    Repeat,
    Timeout,
    Delay,
    RunOnce,
    KeepRunningUntilFailure,
    RateController,
    Precondition,
    AlwaysSuccess,
    AlwaysFailure,
    Sleep,
    SetBlackboard,
    UnsetBlackboard,
    Script,
    ScriptCondition,
    ScriptedStatus,
    SubTree,
)

__all__ = ["BUILTIN_NODES", "BTNode"]
