//! The AI: one [`Ai`] per engine AI instance, seeing its host only through [`Game`].

use crate::game::{Event, Game};

/// One AI instance, playing one team.
#[derive(Default)]
pub struct Ai {}

impl Ai {
    pub fn new() -> Self {
        Ai {}
    }

    /// React to one event from the host.
    pub fn handle_event(&mut self, _game: &mut dyn Game, _event: &Event) {}
}
