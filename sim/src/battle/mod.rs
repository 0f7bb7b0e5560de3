//! Chapter 5 in the simulator: attacks on enemy resource buildings, fought out.
//!
//! A compact world of its own, made for many fast episodes: units move at their speed along a safe
//! path from the threat map, weapons fire at their range with their damage and reload time, hit
//! points run down, units die. Enemy guards (towers, or squads on a leash) protect some building
//! groups; enemy patrols, unknown to the attacker's threat map, roam along routes and fight what
//! they meet. One episode is one attack: the learner picks a group, the fight runs until the group's
//! buildings are gone, our group is gone, or time is up, and Algorithm 1 scores it.
//!
//! - [`units`]: the unit kinds (Balanced-Annihilation-like numbers).
//! - [`layout`]: a scenario, the randomised generator and the layouts of Fig. 5.7 and 5.8.
//! - [`fight`]: the fight.
//!
//! The experiment that trains the attack selector on these battles is `braiin_experiments::ch5`.

pub mod fight;
pub mod layout;
pub mod units;

pub use fight::{run_attack, AttackOutcome, BattleConfig};
pub use layout::{figure_5_7, figure_5_8, random_layout, Layout};
