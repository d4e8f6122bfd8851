"""Pure numpy quadrotor plant: vehicles, rigid-body dynamics with a rotor mixer, disturbances."""
