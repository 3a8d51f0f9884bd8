export {
  AmbientLight, AxesHelper, Box3, BufferAttribute, BufferGeometry, Color, DirectionalLight,
  DoubleSide, GridHelper, Group, Line, LineBasicMaterial, Mesh, MeshLambertMaterial,
  PerspectiveCamera, Plane,
  Raycaster, REVISION, Scene, Sphere, Spherical, Vector2, Vector3, WebGLRenderer,
} from 'three';
