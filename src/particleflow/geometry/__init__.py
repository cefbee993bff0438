"""The particles a case is made of: the tank with its wall and dummy layers, baffles, fluid."""
