//! Reinforcement learning for brAIIn. Knows nothing of Spring: states and actions are dense indices.
