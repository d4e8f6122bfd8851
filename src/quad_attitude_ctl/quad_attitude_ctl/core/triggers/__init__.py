"""Triggers of the attitude loop, one file per rule (docs/triggers.md)."""

from .base import EVENT, HEARTBEAT, NONE, TRIGGERS, Trigger, TriggerParams, command_band, make_trigger

__all__ = ['EVENT', 'HEARTBEAT', 'NONE', 'TRIGGERS', 'Trigger', 'TriggerParams', 'command_band', 'make_trigger']
