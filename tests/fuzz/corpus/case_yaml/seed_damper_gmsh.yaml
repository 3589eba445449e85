kind: damper
gravity: [0, 0, -9.81]
time: {dt: 1.0e-6, duration: 1.0e-4}
mesh: {gmsh: mesh.msh}
loads:
  - {face_set: load, pressure: 1.0e5, curve: [[0, 0], [5.0e-5, 1], [6.0e-5, 0]]}
powder: {density: 8000, stiffness: 5642, restitution: 0.4, friction: 0.4}
interface: cavity
packing:
  place: absolute
  list:
    - {position: [0.0005, 0.0015, 0.0005], radius: 4.0e-4}
