"""The simulated robot (ROS-free): exact spring-damper contacts, the two-mass hopper, the ball.

* :mod:`.dynamics`: a point mass with stops, stepped in closed form with event location.
* :mod:`.plant`: the hopper of Section 4 (Eq. 11-12, Table 1).
* :mod:`.ball`: the ball of Section 3 (Eq. 1-10) and its closed forms.
* :mod:`.params`: the parameter groups ``robot``, ``ball``, ``sim``.
"""
