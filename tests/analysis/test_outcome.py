import numpy as np

from grainsim.analysis import classify_outcome, fragment_labels, outcome_is_final, separation_speed
from grainsim.testing import approx

R = 1.0  # grain radius; the rules are scale free


class State:
    """A hand-built state: rigid pieces added one by one, each with its own
    centre-of-mass velocity and spin."""

    def __init__(self):
        self.positions = np.empty((0, 2))
        self.velocities = np.empty((0, 2))
        self.pairs = np.empty((0, 2), dtype=int)

    def add(self, grain_positions, velocity=(0.0, 0.0), spin=0.0):
        """Add a connected piece; its grains are joined in a chain in the given order."""
        grain_positions = np.asarray(grain_positions, dtype=float).reshape(-1, 2)
        first = len(self.positions)
        indices = np.arange(first, first + len(grain_positions))
        arm = grain_positions - grain_positions.mean(axis=0)
        spin_velocities = spin * np.column_stack((-arm[:, 1], arm[:, 0]))
        velocities = np.asarray(velocity, dtype=float) + spin_velocities
        self.positions = np.vstack([self.positions, grain_positions])
        self.velocities = np.vstack([self.velocities, velocities])
        self.pairs = np.vstack([self.pairs, np.column_stack((indices[:-1], indices[1:]))])
        return self

    def args(self):
        masses = np.ones(len(self.positions))
        labels = fragment_labels(len(masses), self.pairs, masses)
        return labels, self.positions, self.velocities, masses

    def outcome(self):
        return classify_outcome(*self.args())

    def is_final(self):
        return outcome_is_final(*self.args(), np.full(len(self.positions), R))


def block(centre, n_side):
    """Square block of n_side^2 touching grains, listed in a snake so that
    State.add's chain connects them all."""
    rows = []
    for row in range(n_side):
        columns = range(n_side) if row % 2 == 0 else reversed(range(n_side))
        rows.extend((2 * R * column, 2 * R * row) for column in columns)
    grains = np.array(rows)
    return grains - grains.mean(axis=0) + centre


def two_blocks(half_distance, speed, sides=(4, 4), spin=0.0):
    """Blocks centred at -+half_distance on x, moving at -+speed (speed > 0:
    receding); the left one spins."""
    return (
        State()
        .add(block((-half_distance, 0), sides[0]), velocity=(-speed, 0), spin=spin)
        .add(block((half_distance, 0), sides[1]), velocity=(speed, 0))
    )


def line(start, step, n):
    return np.asarray(start, dtype=float) + np.outer(np.arange(n), step)


def test_one_merged_aggregate_is_sticking_and_final():
    state = State().add(block((0, 0), 6), velocity=(0.3, 0.0))
    assert state.outcome() == "sticking"
    assert state.is_final()


def test_merged_aggregate_with_debris_is_sticking():
    state = State().add(block((0, 0), 4))  # 16 of 20 grains
    for k in range(4):
        state.add([(20 * R + 5 * R * k, 0.0)], velocity=(1.0 + k, 0.0))
    assert state.outcome() == "sticking"


def test_two_receding_aggregates_bounce():
    assert two_blocks(6 * R, 1.0).outcome() == "bouncing"


def test_bounce_with_mass_transfer_is_still_bouncing():
    # 25 and 16 grains of 41: the larger one holds more than half of the mass.
    assert two_blocks(8 * R, 1.0, sides=(5, 4)).outcome() == "bouncing"


def test_two_approaching_aggregates_neither_bounce_nor_are_final():
    state = two_blocks(6 * R, -1.0)
    # Each holds exactly half of the mass: not more than half, so no sticking.
    assert state.outcome() == "fragmentation"
    assert not state.is_final()


def test_round_off_does_not_make_one_of_two_halves_sticking():
    # Both halves weigh 1.4, but 0.1 + 1.3 sums to just over half of the total.
    labels = np.array([0, 0, 1, 1])
    positions = np.array([[-3.0, 0.0], [-1.0, 0.0], [1.0, 0.0], [3.0, 0.0]])
    velocities = np.array([[1.0, 0.0], [1.0, 0.0], [-1.0, 0.0], [-1.0, 0.0]])
    masses = np.array([0.1, 1.3, 0.7, 0.7])
    assert classify_outcome(labels, positions, velocities, masses) == "fragmentation"


def test_three_large_receding_pieces_are_fragmentation():
    state = State()
    for angle in (0.0, 2 * np.pi / 3, 4 * np.pi / 3):
        direction = np.array([np.cos(angle), np.sin(angle)])
        state.add(block(12 * R * direction, 3), velocity=direction)
    assert state.outcome() == "fragmentation"


def test_many_small_receding_pieces_are_fragmentation_and_final():
    state = State()
    for angle in 2 * np.pi * np.arange(16) / 16:
        direction = np.array([np.cos(angle), np.sin(angle)])
        state.add([20 * R * direction], velocity=direction)
    assert state.outcome() == "fragmentation"
    assert state.is_final()


def test_far_apart_receding_pieces_are_final_even_when_spinning():
    # Bounding circles disjoint: a rigid piece cannot leave its circle.
    assert two_blocks(20 * R, 0.005, spin=5.0).is_final()


def test_far_apart_approaching_pieces_are_not_final():
    assert not two_blocks(20 * R, -0.005).is_final()


def test_close_receding_pieces_are_final_once_separated_along_their_line():
    # Centres 10 R apart, blocks 8 R wide: circles overlap, a 2 R gap along x.
    assert two_blocks(5 * R, 1.0).is_final()


def test_close_pieces_spinning_faster_than_they_recede_are_not_final():
    # Corner speed 1.0 * 3 sqrt(2) R = 4.2 against a separation speed of 2.
    assert not two_blocks(5 * R, 1.0, spin=1.0).is_final()


def test_receding_grain_heading_for_the_far_wall_of_a_cup_is_not_final():
    # A U-shaped piece at rest; a grain inside it recedes from the U's centre
    # of mass but will hit the right-hand wall.
    left_wall = line((0, 20 * R), (0, -2 * R), 10)
    bottom = line((0, 0), (2 * R, 0), 10)
    right_wall = line((20 * R, 0), (0, 2 * R), 11)
    cup = np.vstack([left_wall, bottom, right_wall])
    state = State().add(cup).add([(14 * R, 15 * R)], velocity=(1.0, 0.0))
    labels, positions, velocities, masses = state.args()
    centre_line = positions[-1] - positions[:-1].mean(axis=0)
    assert velocities[-1] @ centre_line > 0  # the centres do recede
    assert not state.is_final()


def test_separation_speed_is_the_rate_along_the_centre_line():
    assert separation_speed((0, 0), (3, 4), (0, 0), (0.6 * 2, 0.8 * 2)) == approx(2.0)
    assert separation_speed((0, 0), (3, 4), (0, 0), (-4, 3)) == approx(0.0)
    assert separation_speed((0, 0), (3, 4), (1, 1), (0, 0)) == approx(-1.4)
    assert separation_speed((1, 1), (1, 1), (0, 0), (1, 0)) == -np.inf
