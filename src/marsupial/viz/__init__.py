"""The live view: a Foxglove WebSocket server node (:mod:`marsupial.viz.node`) and the 3-D scene
as plain markers (:mod:`marsupial.viz.scene`, pure)."""
