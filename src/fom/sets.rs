//! The sets the figures of merit measure, as predicates on what a point is.

use super::evaluate::Cell;

/// A set over task-position space. Each is a boolean combination of a point's bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Set {
    /// Reachable within limits, obstacles ignored.
    W0,
    /// Reachable collision-free.
    Free,
    /// W0 \ (W_free U O).
    Excluded,
    /// W0 n O.
    Occupied,
    /// Interior node of W_free whose best posture has sigma_min < eps.
    Singular,
    /// Interior node of W_free where some component stays below eps.
    Trap,
    /// Obstacle k's shadow within reach.
    Shadow(usize),
    /// W_free n shadow of obstacle k.
    Behind(usize),
}

impl Set {
    /// Every set measured for a scene of `obstacles` obstacles, in a fixed order.
    pub fn all(obstacles: usize) -> Vec<Set> {
        let mut v = vec![
            Set::W0,
            Set::Free,
            Set::Excluded,
            Set::Occupied,
            Set::Singular,
            Set::Trap,
        ];
        for k in 0..obstacles {
            v.push(Set::Shadow(k));
            v.push(Set::Behind(k));
        }
        v
    }

    /// Whether membership depends on the self-motion search (not geometry alone).
    pub fn needs_search(self) -> bool {
        !matches!(self, Set::Shadow(_))
    }

    /// Whether membership can change with a node's free verdict alone (reachability,
    /// the obstacles and the shadows held): the sets a search miss of a free
    /// configuration moves (`spread`).
    pub fn follows_free(self) -> bool {
        match self {
            Set::W0 | Set::Occupied | Set::Shadow(_) => false,
            Set::Free | Set::Excluded | Set::Singular | Set::Trap | Set::Behind(_) => true,
        }
    }

    /// Whether the set's boundary can run along W0's (the partition of W0, and the
    /// reach behind an obstacle): where it does, its measure takes W0's arcs (`march`),
    /// and it takes W0's finer crossing there (`edges`).
    pub fn shares_reach(self) -> bool {
        match self {
            Set::W0 | Set::Free | Set::Excluded | Set::Occupied | Set::Behind(_) => true,
            Set::Singular | Set::Trap | Set::Shadow(_) => false,
        }
    }

    /// Whether one verified posture at a point settles its membership, and how: Some
    /// (false) for W0 (a converged solve puts the point in it), Some(true) for W_free
    /// and the sets made of it and the geometry (a converged solve at a collision-free
    /// posture puts the point in W_free, so in W_free n shadow and out of the excluded
    /// set); None where a whole search decides (occupied asks nothing of the search,
    /// the singular set and the trap ask about every component).
    pub fn settled_by_posture(self) -> Option<bool> {
        match self {
            Set::W0 => Some(false),
            Set::Free | Set::Excluded | Set::Behind(_) => Some(true),
            Set::Occupied | Set::Singular | Set::Trap | Set::Shadow(_) => None,
        }
    }

    /// The obstacle whose shadow the set involves.
    pub fn obstacle(self) -> Option<usize> {
        match self {
            Set::Shadow(k) | Set::Behind(k) => Some(k),
            _ => None,
        }
    }

    pub fn holds(self, b: &Bits) -> bool {
        match self {
            Set::W0 => b.reach,
            Set::Free => b.free,
            Set::Excluded => b.reach && !b.free && !b.occupied,
            Set::Occupied => b.reach && b.occupied,
            Set::Singular => b.interior && b.singular,
            Set::Trap => b.interior && b.trapped,
            Set::Shadow(_) => b.shadow,
            Set::Behind(_) => b.free && b.shadow,
        }
    }
}

/// What the sets are made of at one point. `shadow` is that of the obstacle of the set
/// being tested.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Bits {
    pub reach: bool,
    pub free: bool,
    pub occupied: bool,
    pub singular: bool,
    pub trapped: bool,
    pub interior: bool,
    pub shadow: bool,
}

impl Bits {
    pub fn of(c: &Cell, eps: f64, interior: bool, shadow: bool) -> Bits {
        Bits {
            reach: c.reachable,
            free: c.free,
            occupied: c.occupied,
            singular: c.singular(eps),
            trapped: c.trapped,
            interior,
            shadow,
        }
    }

    /// Whether the bits that come from the self-motion search differ.
    pub fn search_differs(&self, o: &Bits) -> bool {
        (self.reach, self.free, self.singular, self.trapped)
            != (o.reach, o.free, o.singular, o.trapped)
    }
}
