// Included through a computed name by computed-include-radiosity.pov.
global_settings { assumed_gamma 1.0 radiosity { count 20 error_bound 1.8 recursion_limit 1 nearest_count 3 } }
