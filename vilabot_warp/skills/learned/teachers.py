"""Which skills have a DAgger teacher that decides from the student's own memory.

A module of its own, importing nothing heavy, so that a bad ``--policy field-teacher`` or
``--teacher fields`` is answered before Warp loads.
"""

#: The Find skills' field teacher (``field_teacher.py``), GazeAtObj's aim teacher
#: (``aim_teacher.py``) and PlaceObj's (``place.py``): ``--teacher fields``, ``--policy field-teacher``.
MEMORY_TEACHER_SKILLS = ("find_per", "find_obj", "find_tar", "gaze_at_obj", "place_obj")
