//! OpenSim files (.osim models 2.x-4.x, .sto/.mot storage, CSV tables) to typed documents; no physics.
