"""The procedural home generator, in stages. ``home.generate_layout(name, seed)`` runs them.

1. ``floor_plan``: rooms as a slicing plan of the house, walls, doorways (a spanning tree plus a
   few extra doors between public rooms). ``structure`` turns it into floors, walls with the
   doorways cut, door frames and ceilings.
2. ``furnishing``: each room's furniture from the catalogue's room lists, placed by the rules in
   ``scene.placement_rules`` (against a wall, free-standing, facing / in front of / beside
   another piece, chairs at tables, a TV on its stand), each placement checked on a
   ``room_grid.RoomGrid`` so doorways stay connected and receptacles keep standing room.
3. ``people``: 1-3 people at activity spots fitting their room (on a seat, at a counter,
   standing), and alternative standing anchors.
4. ``reachability``: the free-space grid on the finished triangles, the robot start region,
   receptacle viewpoints, and the check that every receptacle, person and room is reachable.
5. ``objects``: pickable objects on receptacle surfaces.

``layout`` holds the records they share (``HomeConfig``, ``Room``, ``Door``, ``HomeLayout``, ...)
and ``rects`` the 2-D rectangle helpers; ``home`` is the orchestrator (``generate_layout``). A stage
imports only ``layout``, ``rects``, ``room_grid`` and the stages before it, and ``home`` imports
the stages, so there are no cycles. ``scene.generator`` re-exports the public names at their old
path. Nothing here runs on import.
"""
