"""Software-in-the-loop simulation of a pneumatic-muscle joint under adaptive NN control."""
