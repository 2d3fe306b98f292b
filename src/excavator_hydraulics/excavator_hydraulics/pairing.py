"""Pairs two message streams by exact stamp (plumbing of the node; pure Python, no rclpy).

dynamics_node publishes a torques and a cylinders message per setpoint with the same stamp; the
two topics are not ordered against each other, so either may arrive first. Each side keeps only
the latest message per stamp and at most ``capacity`` stamps, dropping the oldest, so a stream
whose partner never comes cannot grow memory.

Messages carry no publisher identity (rclpy Jazzy's message info has no publisher GID), so when
either topic has more than one publisher, two stacks' messages of one stamp could meet: then
nothing pairs, and what was pending is dropped, until each topic has one publisher again.
"""

from collections import OrderedDict


class StampPairs:
    """Holds unpaired messages of two sides, 'torques' and 'cylinders', keyed by stamp (ns)."""

    SIDES = ('torques', 'cylinders')

    def __init__(self, capacity: int = 64):
        if capacity < 1:
            raise ValueError(f'capacity: must be at least 1, got {capacity}')
        self._capacity = capacity
        self._pending = {side: OrderedDict() for side in self.SIDES}
        self.dropped_count = 0
        self.ambiguous_count = 0

    def add(self, side: str, stamp_ns: int, value, publisher_count: int = 1):
        """Store one side's value; return (torques, cylinders) once both sides hold the stamp.

        ``publisher_count`` is the most publishers either topic has as the value arrives.
        """
        if publisher_count > 1:
            self.ambiguous_count += 1 + sum(map(len, self._pending.values()))
            for pending in self._pending.values():
                pending.clear()
            return None
        other = self.SIDES[1 - self.SIDES.index(side)]
        partner = self._pending[other].pop(stamp_ns, None)
        if partner is not None:
            self._pending[side].pop(stamp_ns, None)
            return (value, partner) if side == 'torques' else (partner, value)
        pending = self._pending[side]
        pending.pop(stamp_ns, None)
        pending[stamp_ns] = value
        while len(pending) > self._capacity:
            pending.popitem(last=False)
            self.dropped_count += 1
        return None

    def pending_count(self, side: str) -> int:
        return len(self._pending[side])

    def counts(self) -> dict:
        """Return the messages dropped (ambiguous, unpaired) and pending per side, by name."""
        return {'ambiguous_dropped_count': self.ambiguous_count,
                'unpaired_dropped_count': self.dropped_count,
                **{f'pending_{side}_count': self.pending_count(side) for side in self.SIDES}}
