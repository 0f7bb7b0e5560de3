//! What the experiments and training write for people to read: plots ([`plot`]), a greedy
//! episode's policy page ([`policy`]) and the Q-table view ([`qtable`]).

pub mod plot;
pub mod policy;
pub mod qtable;
