"""Units and sign conventions, defined once for the whole package.

Units
-----
SI everywhere: angles [rad], time [s], torque [N·m], length [m],
inertia [kg·m²], torsional stiffness [N·m/rad], linear mesh stiffness [N/m],
mesh damping [N·s/m], force [N].  Degrees appear only in data files and plot
labels, and are converted at the boundary.

Rotation
--------
Every angle is positive in the sense the engine turns the member it drives
(reflected through each mesh), so a positive engine speed gives positive
speeds everywhere and the mean engine torque is positive.

Relative displacement of a gear pair
------------------------------------
``q = r_b,driving * theta_driving - r_b,driven * theta_driven``   [m]

measured along the line of action.  This is the *negative* of Zhao (2002)
eq 2.10/2.14 (which writes driven minus driving).  We flip it so that the
region names match the physics and the thesis's own words (§5.2: drag "holds
back the driven gear from coast side impact"):

* drive side   ``q > b``:  the driving gear leads and its drive flank pushes
  the driven gear forward (this is where drag torque pushes the pair);
* separation   ``|q| <= b``;
* coast side   ``q < -b``:  the driven gear overruns and hits the back flank.

``b`` is *half* the circumferential free play along the line of action
(Zhao's 1.25e-4 m; total play 2b = 0.25 mm).

With the thesis's literal sign, drag would push the pair to ``q < -b`` while
the text calls the drag-loaded contact the drive side; the contact law is odd
in ``q``, so flipping ``q`` leaves every equation's physics unchanged and only
mirrors plots of q.

Contact force (eq 2.11), force of the driving gear on the driven gear along
the line of action, positive forward:

``f_n = k(t)(q - b) + c q'``  for ``q > b``;  ``0`` for ``|q| <= b``;
``f_n = k(t)(q + b) + c q'``  for ``q < -b``.

Damping acts only in contact, as in eq 2.11.

Rattle SDOF (eq 2.10 in our sign)
---------------------------------
``m_e q'' + f_n(t, q, q') = m_e r_b,driving theta''_driving + tau_d / r_b,driven``

with ``m_e = I_driven / r_b,driven**2`` [kg].

Drag torque
-----------
``tau_d >= 0`` [N·m] acts on the loose (driven) gear and opposes its positive
rotation.
"""




#: Contact region labels (see the module docstring).
DRIVE = 1


FREE = 0


COAST = -1


REGION_NAMES = {DRIVE: "drive", FREE: "free", COAST: "coast"}

