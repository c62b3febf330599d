"""Query points: object masks, their statistics and the algorithmic query sampler."""
