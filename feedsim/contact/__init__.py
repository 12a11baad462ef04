"""Contact and solver regimes as values, numerical devices, and pure Coulomb reference predictors.

* :mod:`feedsim.contact.regime`: frozen dataclasses for ``<option>`` and default-class contact
  settings, applied to a ``dm_control.mjcf`` root and written into a recording's metadata.
* :mod:`feedsim.contact.normal_load`: the normal-load scaling numerical device (opt-in).
* :mod:`feedsim.contact.coulomb`: pure numpy Coulomb predictors (flat-disc sliding, point
  parts, 1-D drift), the references MuJoCo's friction is checked against.
* ``feedsim.contact.<device>``: each device's regime values.

This package never imports a device package.
"""
