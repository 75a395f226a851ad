"""Controller tuning: problems that map a parameter vector to controllers and a batched cost J."""
