// replay.html's script: decodes the run's data (written by tools/real-explore/replay_page.cpp;
// the encoding is described in docs/usage.md, "The replay page") and draws it with three.js.
//
// URL parameters (also what the browser test uses): t=SECONDS or t=end moves the time slider;
// layers=a,b,... shows only those layers; chrome=0 hides the panels; view=top looks straight
// down, view=follow follows the vehicle; play=1 starts playing at speed=N (1 to 32); selftest=1 writes what was drawn into #replay-status as JSON.
(function () {
  'use strict';

  var D = JSON.parse(document.getElementById('replay-data').textContent);
  var params = new URLSearchParams(window.location.search);

  // ---------------------------------------------------------------- decoding
  function bytesOf(b64) {
    var s = window.atob(b64), u = new Uint8Array(s.length);
    for (var i = 0; i < s.length; ++i) u[i] = s.charCodeAt(i);
    return u;
  }
  function Reader(bytes) { this.b = bytes; this.i = 0; }
  Reader.prototype.varint = function () {
    // Up to 2^53 exactly: multiplication, not 32-bit shifts.
    var r = 0, m = 1, c;
    do {
      if (this.i >= this.b.length) throw new Error('replay data ends early');
      c = this.b[this.i++];
      r += (c & 127) * m;
      m *= 128;
    } while (c & 128);
    return r;
  };
  Reader.prototype.signed = function () {
    var u = this.varint();
    return u % 2 ? -(u + 1) / 2 : u / 2;
  };
  Reader.prototype.set = function () {
    var n = this.varint(), out = new Array(n), v = 0;
    for (var k = 0; k < n; ++k) { v += this.varint(); out[k] = v; }
    return out;
  };
  Reader.prototype.points = function () {
    var n = this.varint(), out = new Float32Array(3 * n), q = D.quantum, x = 0, y = 0, z = 0;
    for (var k = 0; k < n; ++k) {
      x += this.signed(); y += this.signed(); z += this.signed();
      out[3 * k] = x * q; out[3 * k + 1] = y * q; out[3 * k + 2] = z * q;
    }
    return out;
  };

  function decodePath(p) {
    var tr = new Reader(bytesOf(p.t)), yr = new Reader(bytesOf(p.yaw));
    var n = tr.varint(); yr.varint();
    var t = new Float64Array(n), yaw = new Float32Array(n), ms = 0, my = 0;
    for (var k = 0; k < n; ++k) {
      ms += tr.signed(); my += yr.signed();
      t[k] = ms / 1000; yaw[k] = my / 1000;
    }
    return { t: t, yaw: yaw, p: new Reader(bytesOf(p.p)).points() };
  }

  function decodeFrames() {
    var r = new Reader(bytesOf(D.frames)), frames = [];
    for (var k = 0; k < D.frame_t.length; ++k) {
      var f = { t: D.frame_t[k], mode: D.modes[D.frame_mode[k]] };
      f.occRemoved = r.set();
      f.occAdded = r.set();
      f.frontierRemoved = r.set();
      f.frontierCells = r.set();
      f.frontierClusters = new Array(f.frontierCells.length);
      for (var c = 0; c < f.frontierCells.length; ++c) f.frontierClusters[c] = r.varint();
      f.nodesKept = r.varint();
      f.nodesNew = r.points();
      f.edgesRemoved = r.set();
      f.edgesAdded = r.set();
      f.plan = r.points();
      f.graphPath = r.points();
      frames.push(f);
    }
    if (r.i !== r.b.length) throw new Error('replay data: ' + (r.b.length - r.i) + ' bytes left over');
    return frames;
  }

  var truth = decodePath(D.truth), estimate = decodePath(D.estimate), frames = decodeFrames();
  var dims = D.grid_dims, lo = D.grid_lo, res = D.resolution;
  var nx = dims[0], ny = dims[1], nz = dims[2], nVoxels = nx * ny * nz;
  var bmin = D.bounds[0], bmax = D.bounds[1];
  var endT = Math.max(D.end_t, frames.length ? frames[frames.length - 1].t : 0);

  // ---------------------------------------------------------------- state at a frame
  // Frames are changes: the state at frame k is frames 0..k applied in order. Going back
  // starts again from nothing (a few million set operations at most, tens of ms).
  var S;
  function resetState() {
    S = { frame: -1, occ: new Uint8Array(nVoxels), occCount: 0, frontier: new Map(), nodes: [], edges: new Set() };
  }
  function applyFrame(f) {
    var i;
    for (i = 0; i < f.occRemoved.length; ++i) { S.occ[f.occRemoved[i]] = 0; --S.occCount; }
    for (i = 0; i < f.occAdded.length; ++i) { S.occ[f.occAdded[i]] = 1; ++S.occCount; }
    for (i = 0; i < f.frontierRemoved.length; ++i) S.frontier.delete(f.frontierRemoved[i]);
    for (i = 0; i < f.frontierCells.length; ++i) S.frontier.set(f.frontierCells[i], f.frontierClusters[i]);
    S.nodes.length = 3 * f.nodesKept;
    for (i = 0; i < f.nodesNew.length; ++i) S.nodes.push(f.nodesNew[i]);
    for (i = 0; i < f.edgesRemoved.length; ++i) S.edges.delete(f.edgesRemoved[i]);
    for (i = 0; i < f.edgesAdded.length; ++i) S.edges.add(f.edgesAdded[i]);
  }
  function seekFrame(k) {
    if (k < S.frame) resetState();
    while (S.frame < k) applyFrame(frames[++S.frame]);
  }
  /// Index of the last entry of the ascending array a that is <= t (-1 when none).
  function lastAtOrBefore(a, t) {
    var l = 0, h = a.length - 1, best = -1;
    while (l <= h) {
      var m = (l + h) >> 1;
      if (a[m] <= t + 1e-9) { best = m; l = m + 1; } else { h = m - 1; }
    }
    return best;
  }

  // ---------------------------------------------------------------- colours
  var MODE_COLOURS = { startup: '#7f7f7f', local: '#2ca02c', global: '#1f77b4', 'loop-closing': '#d62728',
                       'return-home': '#8c564b', finished: '#111111' };
  function modeColour(m) { return MODE_COLOURS[m] || '#9467bd'; }
  var TRUTH = '#0047ff', ESTIMATE = '#ff6a00', GRAPH = '#1e8c5a', LOOPS = '#e0118c', GRAPH_PATH = '#8a4fff';
  var BACKGROUND = '#f2f2f2';
  /// Height colour of a voxel centre z (octovis's rainbow, pastel so that paths stand out).
  function heightColour(z, out) {
    var s = Math.min(1, Math.max(0, (z - bmin[2]) / Math.max(1e-6, bmax[2] - bmin[2])));
    var c = new THREE.Color().setHSL(0.72 * (1 - s), 0.55, 0.62);
    out[0] = c.r; out[1] = c.g; out[2] = c.b;
  }
  function clusterColour(n) {
    if (!n) return new THREE.Color('#888888');
    return new THREE.Color().setHSL((n * 0.61803398875) % 1, 0.85, 0.45);
  }

  // ---------------------------------------------------------------- layers
  var LAYERS = [
    ['voxels', 'occupied voxels', '#9ab0d8'], ['floor', 'floor', '#b39ddb'], ['ceiling', 'ceiling', '#ef9a9a'],
    ['truth', 'true path', TRUTH], ['estimate', 'estimated path', ESTIMATE], ['graph', 'pose graph', GRAPH],
    ['loops', 'loop closures', LOOPS], ['frontier', 'frontier cells', '#888888'], ['clusters', 'clusters', '#e6a700'],
    ['plan', 'local step / plan', MODE_COLOURS.local], ['graphpath', 'global path', GRAPH_PATH],
    ['vehicle', 'vehicle + camera', '#333333']
  ];
  var show = {};
  var only = params.get('layers');
  LAYERS.forEach(function (l) {
    show[l[0]] = only ? only.split(',').indexOf(l[0]) >= 0 : l[0] !== 'ceiling';
  });

  // ---------------------------------------------------------------- three.js scene
  var view = document.getElementById('view');
  var renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(window.innerWidth, window.innerHeight);
  renderer.setClearColor(BACKGROUND);
  view.appendChild(renderer.domElement);
  var scene = new THREE.Scene();
  var centre = new THREE.Vector3((bmin[0] + bmax[0]) / 2, (bmin[1] + bmax[1]) / 2, (bmin[2] + bmax[2]) / 2);
  var extent = Math.max(bmax[0] - bmin[0], bmax[1] - bmin[1]);
  var camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight, 0.05, 50 * extent + 100);
  camera.up.set(0, 0, 1);
  var controls = new THREE.OrbitControls(camera, renderer.domElement);
  /// The views: all of V from the south, from straight above, or following the vehicle from
  /// behind and above (the camera keeps its offset from the vehicle as it flies).
  var viewMode = 'overview';
  function setView(mode) {
    viewMode = mode;
    var aspect = window.innerWidth / window.innerHeight;
    var fit = 0.68 * Math.max(bmax[1] - bmin[1], (bmax[0] - bmin[0]) / aspect) / Math.tan(20 * Math.PI / 180);
    controls.target.copy(centre);
    if (mode === 'top') {
      camera.position.set(centre.x, centre.y - 0.001 * fit, centre.z + fit);
    } else if (mode === 'follow') {
      controls.target.copy(vehicle.position);
      camera.position.copy(vehicle.position).add(new THREE.Vector3(-3, -8, 9));
    } else {
      camera.position.set(centre.x, centre.y - 0.75 * fit, centre.z + 0.85 * fit);
    }
    controls.update();
  }
  function follow() {
    if (viewMode !== 'follow') return;
    var offset = camera.position.clone().sub(controls.target);
    controls.target.copy(vehicle.position);
    camera.position.copy(vehicle.position).add(offset);
    controls.update();
  }

  // V's outline
  (function () {
    var box = new THREE.Box3(new THREE.Vector3(bmin[0], bmin[1], bmin[2]), new THREE.Vector3(bmax[0], bmax[1], bmax[2]));
    var helper = new THREE.Box3Helper(box, new THREE.Color('#999999'));
    scene.add(helper);
  })();

  function basic(colour) { return new THREE.MeshBasicMaterial({ color: colour, side: THREE.DoubleSide }); }

  /// Segments [a0, b0, a1, b1, ...] (flat xyz) as thick ribbons: a horizontal and a vertical
  /// strip per segment, so that they read from above and from the side. drawSegments(n) shows
  /// the first n.
  function Ribbons(width, colour) {
    this.width = width;
    this.mesh = new THREE.Mesh(new THREE.BufferGeometry(), basic(colour));
    this.mesh.frustumCulled = false;
    scene.add(this.mesh);
  }
  Ribbons.prototype.set = function (seg) {
    var n = seg.length / 6, pos = new Float32Array(n * 8 * 3), idx = new Uint32Array(n * 12), h = this.width / 2;
    for (var s = 0; s < n; ++s) {
      var ax = seg[6 * s], ay = seg[6 * s + 1], az = seg[6 * s + 2], bx = seg[6 * s + 3], by = seg[6 * s + 4], bz = seg[6 * s + 5];
      var dx = bx - ax, dy = by - ay, l = Math.sqrt(dx * dx + dy * dy);
      var px = l > 1e-9 ? -dy / l * h : h, py = l > 1e-9 ? dx / l * h : 0;
      var v = [ax - px, ay - py, az, ax + px, ay + py, az, bx - px, by - py, bz, bx + px, by + py, bz,
               ax, ay, az - h, ax, ay, az + h, bx, by, bz - h, bx, by, bz + h];
      pos.set(v, s * 24);
      var o = s * 8;
      idx.set([o, o + 1, o + 2, o + 1, o + 3, o + 2, o + 4, o + 5, o + 6, o + 5, o + 7, o + 6], s * 12);
    }
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
    g.setIndex(new THREE.BufferAttribute(idx, 1));
    this.mesh.geometry.dispose();
    this.mesh.geometry = g;
    this.count = n;
  };
  Ribbons.prototype.draw = function (n) { this.mesh.geometry.setDrawRange(0, 12 * Math.max(0, Math.min(n, this.count))); };
  function polylineSegments(p) {
    var n = p.length / 3, seg = new Float32Array(Math.max(0, n - 1) * 6);
    for (var k = 0; k + 1 < n; ++k) seg.set(p.subarray(3 * k, 3 * k + 6), 6 * k);
    return seg;
  }

  // The paths: built once, shown up to t.
  var truthRibbons = new Ribbons(0.12, TRUTH), estimateRibbons = new Ribbons(0.08, ESTIMATE);
  truthRibbons.set(polylineSegments(truth.p));
  estimateRibbons.set(polylineSegments(estimate.p));

  // Loop links, ordered by time.
  var loopRibbons = new Ribbons(0.1, LOOPS);
  (function () {
    var seg = new Float32Array(D.loops.length * 6);
    D.loops.forEach(function (l, k) { seg.set(l[1].concat(l[2]), 6 * k); });
    loopRibbons.set(seg);
  })();
  var loopTimes = D.loops.map(function (l) { return l[0]; });
  var loopEnds = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ color: LOOPS, size: 7, sizeAttenuation: false }));
  (function () {
    var p = new Float32Array(D.loops.length * 6);
    D.loops.forEach(function (l, k) { p.set(l[1].concat(l[2]), 6 * k); });
    loopEnds.geometry.setAttribute('position', new THREE.BufferAttribute(p, 3));
    scene.add(loopEnds);
  })();

  // Rebuilt per frame.
  var voxelMesh = new THREE.Mesh(new THREE.BufferGeometry(), new THREE.MeshBasicMaterial({ vertexColors: THREE.VertexColors }));
  var frontierPoints = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ size: 0.8 * res, vertexColors: THREE.VertexColors }));
  var clusterBoxes = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ vertexColors: THREE.VertexColors }));
  var clusterCentres = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ size: 9, sizeAttenuation: false, vertexColors: THREE.VertexColors }));
  // The graph's edges are many (every clear pair of nearby nodes): drawn faint, under the paths.
  var graphEdges = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: GRAPH, transparent: true, opacity: 0.3 }));
  var graphNodes = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ color: GRAPH, size: 5, sizeAttenuation: false }));
  var planRibbons = new Ribbons(0.22, MODE_COLOURS.local);
  var graphPathRibbons = new Ribbons(0.1, GRAPH_PATH);
  var graphPathNodes = new THREE.Points(new THREE.BufferGeometry(), new THREE.PointsMaterial({ color: GRAPH_PATH, size: 8, sizeAttenuation: false }));
  [voxelMesh, frontierPoints, clusterBoxes, clusterCentres, graphEdges, graphNodes, graphPathNodes].forEach(function (o) {
    o.frustumCulled = false;
    scene.add(o);
  });
  function replaceGeometry(obj, attributes, index) {
    var g = new THREE.BufferGeometry();
    Object.keys(attributes).forEach(function (k) { g.setAttribute(k, new THREE.BufferAttribute(attributes[k], 3)); });
    if (index) g.setIndex(new THREE.BufferAttribute(index, 1));
    obj.geometry.dispose();
    obj.geometry = g;
  }

  // The vehicle: a body in the mode's colour and the camera frustum out to r_max.
  var vehicle = new THREE.Group();
  var bodyMaterial = basic(MODE_COLOURS.startup);
  vehicle.add(new THREE.Mesh(new THREE.BoxGeometry(0.5, 0.4, 0.16), bodyMaterial));
  var nose = new THREE.Mesh(new THREE.ConeGeometry(0.12, 0.35, 12), basic('#222222'));
  nose.rotation.z = -Math.PI / 2;
  nose.position.x = 0.35;
  vehicle.add(nose);
  (function () {
    var c = D.camera_corners, p = [];
    for (var k = 0; k < c.length; ++k) {
      p.push(0, 0, 0); p.push.apply(p, c[k]);
      p.push.apply(p, c[k]); p.push.apply(p, c[(k + 1) % c.length]);
    }
    var g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(p), 3));
    vehicle.add(new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color: '#333333' })));
  })();
  scene.add(vehicle);

  // ---------------------------------------------------------------- per-frame geometry
  var FACES = [ // neighbour offset, 4 corners (unit cube), shade
    [[1, 0, 0], [[1, 0, 0], [1, 1, 0], [1, 1, 1], [1, 0, 1]], 0.82],
    [[-1, 0, 0], [[0, 0, 0], [0, 0, 1], [0, 1, 1], [0, 1, 0]], 0.72],
    [[0, 1, 0], [[0, 1, 0], [0, 1, 1], [1, 1, 1], [1, 1, 0]], 0.9],
    [[0, -1, 0], [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1]], 0.66],
    [[0, 0, 1], [[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]], 1.0],
    [[0, 0, -1], [[0, 0, 0], [0, 1, 0], [1, 1, 0], [1, 0, 0]], 0.5]
  ];
  var drawn = { voxels: 0, faces: 0, frontier: 0, clusters: 0, nodes: 0, edges: 0 };

  function voxelShown(iz) {
    var zc = (lo[2] + iz + 0.5) * res;
    if (zc < D.band[0]) return show.floor;
    if (zc > D.band[1]) return show.ceiling;
    return true;
  }
  function buildVoxels() {
    var layerShown = new Uint8Array(nz), iz, i;
    for (iz = 0; iz < nz; ++iz) layerShown[iz] = voxelShown(iz) ? 1 : 0;
    var occ = S.occ, sxy = nx * ny;
    function visible(x, y, z) {
      return x >= 0 && y >= 0 && z >= 0 && x < nx && y < ny && z < nz && layerShown[z] && occ[x + nx * (y + ny * z)];
    }
    var faces = 0, voxels = 0, x, y, z, f;
    for (i = 0; i < nVoxels; ++i) {
      if (!occ[i]) continue;
      z = Math.floor(i / sxy);
      if (!layerShown[z]) continue;
      x = i % nx; y = Math.floor(i / nx) % ny;
      ++voxels;
      for (f = 0; f < 6; ++f) if (!visible(x + FACES[f][0][0], y + FACES[f][0][1], z + FACES[f][0][2])) ++faces;
    }
    var pos = new Float32Array(faces * 12), col = new Float32Array(faces * 12), idx = new Uint32Array(faces * 6);
    var rgb = [0, 0, 0], n = 0;
    for (i = 0; i < nVoxels; ++i) {
      if (!occ[i]) continue;
      z = Math.floor(i / sxy);
      if (!layerShown[z]) continue;
      x = i % nx; y = Math.floor(i / nx) % ny;
      var ox = (lo[0] + x) * res, oy = (lo[1] + y) * res, oz = (lo[2] + z) * res;
      heightColour(oz + 0.5 * res, rgb);
      for (f = 0; f < 6; ++f) {
        var F = FACES[f];
        if (visible(x + F[0][0], y + F[0][1], z + F[0][2])) continue;
        for (var c = 0; c < 4; ++c) {
          var v = 4 * n + c;
          pos[3 * v] = ox + F[1][c][0] * res; pos[3 * v + 1] = oy + F[1][c][1] * res; pos[3 * v + 2] = oz + F[1][c][2] * res;
          col[3 * v] = rgb[0] * F[2]; col[3 * v + 1] = rgb[1] * F[2]; col[3 * v + 2] = rgb[2] * F[2];
        }
        idx.set([4 * n, 4 * n + 1, 4 * n + 2, 4 * n, 4 * n + 2, 4 * n + 3], 6 * n);
        ++n;
      }
    }
    replaceGeometry(voxelMesh, { position: pos, color: col }, idx);
    drawn.voxels = voxels;
    drawn.faces = faces;
  }

  function centreOf(i, out) {
    out[0] = (lo[0] + i % nx + 0.5) * res;
    out[1] = (lo[1] + Math.floor(i / nx) % ny + 0.5) * res;
    out[2] = (lo[2] + Math.floor(i / (nx * ny)) + 0.5) * res;
  }
  function buildFrontier() {
    var n = S.frontier.size, pos = new Float32Array(3 * n), col = new Float32Array(3 * n), k = 0, p = [0, 0, 0];
    var boxes = new Map();
    S.frontier.forEach(function (cluster, cell) {
      centreOf(cell, p);
      pos.set(p, 3 * k);
      var c = clusterColour(cluster);
      col[3 * k] = c.r; col[3 * k + 1] = c.g; col[3 * k + 2] = c.b;
      ++k;
      if (!cluster) return;
      var b = boxes.get(cluster);
      if (!b) boxes.set(cluster, b = { min: p.slice(), max: p.slice(), sum: [0, 0, 0], n: 0 });
      for (var a = 0; a < 3; ++a) {
        b.min[a] = Math.min(b.min[a], p[a]); b.max[a] = Math.max(b.max[a], p[a]); b.sum[a] += p[a];
      }
      ++b.n;
    });
    replaceGeometry(frontierPoints, { position: pos, color: col });
    // Each cluster: its cells' bounding box (cells as cubes) and its centre p_w, the cells' mean.
    var lines = [], lcol = [], cpos = [], ccol = [];
    boxes.forEach(function (b, cluster) {
      var c = clusterColour(cluster), h = res / 2;
      var x0 = b.min[0] - h, y0 = b.min[1] - h, z0 = b.min[2] - h, x1 = b.max[0] + h, y1 = b.max[1] + h, z1 = b.max[2] + h;
      var e = [x0, y0, z0, x1, y0, z0, x1, y0, z0, x1, y1, z0, x1, y1, z0, x0, y1, z0, x0, y1, z0, x0, y0, z0,
               x0, y0, z1, x1, y0, z1, x1, y0, z1, x1, y1, z1, x1, y1, z1, x0, y1, z1, x0, y1, z1, x0, y0, z1,
               x0, y0, z0, x0, y0, z1, x1, y0, z0, x1, y0, z1, x1, y1, z0, x1, y1, z1, x0, y1, z0, x0, y1, z1];
      for (var k2 = 0; k2 < e.length; k2 += 3) { lines.push(e[k2], e[k2 + 1], e[k2 + 2]); lcol.push(c.r, c.g, c.b); }
      cpos.push(b.sum[0] / b.n, b.sum[1] / b.n, b.sum[2] / b.n);
      ccol.push(c.r, c.g, c.b);
    });
    replaceGeometry(clusterBoxes, { position: new Float32Array(lines), color: new Float32Array(lcol) });
    replaceGeometry(clusterCentres, { position: new Float32Array(cpos), color: new Float32Array(ccol) });
    drawn.frontier = n;
    drawn.clusters = boxes.size;
  }

  function buildGraph() {
    replaceGeometry(graphNodes, { position: new Float32Array(S.nodes) });
    var seg = new Float32Array(6 * S.edges.size), k = 0, nodes = S.nodes, nNodes = nodes.length / 3;
    S.edges.forEach(function (key) {
      var a = Math.floor(key / 1048576), b = key % 1048576;
      if (a >= nNodes || b >= nNodes) return;
      seg.set([nodes[3 * a], nodes[3 * a + 1], nodes[3 * a + 2], nodes[3 * b], nodes[3 * b + 1], nodes[3 * b + 2]], 6 * k++);
    });
    replaceGeometry(graphEdges, { position: seg.subarray(0, 6 * k) });
    drawn.nodes = nNodes;
    drawn.edges = k;
  }

  function buildPlan(f) {
    planRibbons.set(polylineSegments(f.plan));
    planRibbons.draw(Infinity);
    planRibbons.mesh.material.color.set(modeColour(f.mode));
    graphPathRibbons.set(polylineSegments(f.graphPath));
    graphPathRibbons.draw(Infinity);
    replaceGeometry(graphPathNodes, { position: f.graphPath });
  }

  // ---------------------------------------------------------------- time
  var slider = document.getElementById('slider'), clock = document.getElementById('clock');
  slider.max = String(endT);
  var now = { t: 0, frame: -2 };

  function poseAt(path, t) {
    var k = lastAtOrBefore(path.t, t);
    if (k < 0) k = 0;
    return { k: k, x: path.p[3 * k], y: path.p[3 * k + 1], z: path.p[3 * k + 2], yaw: path.yaw[k] };
  }
  function valueAt(series, t) {
    var k = lastAtOrBefore(D.timeline.t, t);
    return k < 0 ? null : D.timeline[series][k];
  }

  function applyVisibility() {
    voxelMesh.visible = show.voxels;
    truthRibbons.mesh.visible = show.truth;
    estimateRibbons.mesh.visible = show.estimate;
    graphEdges.visible = graphNodes.visible = show.graph;
    loopRibbons.mesh.visible = loopEnds.visible = show.loops;
    frontierPoints.visible = show.frontier;
    clusterBoxes.visible = clusterCentres.visible = show.clusters;
    planRibbons.mesh.visible = show.plan;
    graphPathRibbons.mesh.visible = graphPathNodes.visible = show.graphpath;
    vehicle.visible = show.vehicle;
  }

  function setTime(t, force) {
    t = Math.max(0, Math.min(endT, t));
    now.t = t;
    var k = Math.max(0, lastAtOrBefore(D.frame_t, t));
    if (k !== now.frame || force) {
      seekFrame(k);
      buildVoxels();
      buildFrontier();
      buildGraph();
      buildPlan(frames[k]);
      now.frame = k;
    }
    var f = frames[k];
    var tp = poseAt(truth, t), ep = poseAt(estimate, t);
    truthRibbons.draw(tp.k);
    estimateRibbons.draw(ep.k);
    loopRibbons.draw(lastAtOrBefore(loopTimes, t) + 1);
    loopEnds.geometry.setDrawRange(0, 2 * (lastAtOrBefore(loopTimes, t) + 1));
    vehicle.position.set(tp.x, tp.y, tp.z);
    vehicle.rotation.set(0, 0, tp.yaw);
    bodyMaterial.color.set(modeColour(f.mode));
    follow();
    applyVisibility();
    // Panel and inset.
    document.getElementById('mode-swatch').style.background = modeColour(f.mode);
    document.getElementById('mode-label').textContent = 'mode: ' + f.mode;
    var cov = valueAt('coverage', t), ape = valueAt('ape_m', t);
    document.getElementById('stats').textContent =
      't ' + t.toFixed(1) + ' s of ' + endT.toFixed(1) + ' s\n' +
      'coverage ' + (cov === null ? '–' : (100 * cov).toFixed(1) + ' %') +
      ' · pose error ' + (ape === null ? '–' : ape.toFixed(2) + ' m') + '\n' +
      'occupied ' + drawn.voxels + ' voxels shown (' + S.occCount + ' in all)\n' +
      'frontier ' + drawn.frontier + ' cells in ' + drawn.clusters + ' clusters\n' +
      'graph ' + drawn.nodes + ' nodes, ' + drawn.edges + ' edges · loops ' + (lastAtOrBefore(loopTimes, t) + 1);
    if (document.activeElement !== slider) slider.value = String(t);
    clock.textContent = t.toFixed(1) + ' / ' + endT.toFixed(1) + ' s';
    drawInset(t);
    renderer.render(scene, camera);
    if (selftest) writeStatus();
  }

  /// selftest=1: what is drawn now, as JSON in #replay-status (kept current while playing).
  var selftest = params.get('selftest') === '1';
  function writeStatus() {
    var gl = renderer.getContext(), status = document.getElementById('replay-status');
    status.textContent = JSON.stringify({
      t: now.t, frame: now.frame, frames: frames.length, mode: frames[now.frame].mode, occupied: S.occCount,
      voxels_drawn: drawn.voxels, frontier: drawn.frontier, clusters: drawn.clusters, nodes: drawn.nodes,
      edges: drawn.edges, truth_points: poseAt(truth, now.t).k + 1, loops: lastAtOrBefore(loopTimes, now.t) + 1,
      playing: playing, speed: Number(speed.value), renderer: gl.getParameter(gl.RENDERER), webgl_error: gl.getError()
    });
    status.hidden = false;
  }

  // ---------------------------------------------------------------- inset
  var inset = document.getElementById('inset-canvas'), ictx = inset.getContext('2d');
  function drawInset(t) {
    var W = inset.width, H = inset.height, L = 40, R = 44, T = 22, B = 22, w = W - L - R, h = H - T - B;
    var tl = D.timeline, apeMax = 0.5;
    tl.ape_m.forEach(function (v) { apeMax = Math.max(apeMax, v); });
    apeMax = Math.ceil(apeMax * 2) / 2;
    ictx.clearRect(0, 0, W, H);
    ictx.fillStyle = '#fff';
    ictx.fillRect(0, 0, W, H);
    ictx.strokeStyle = '#ccc';
    ictx.strokeRect(L, T, w, h);
    ictx.font = '11px system-ui, sans-serif';
    ictx.fillStyle = '#222';
    ictx.fillText('coverage [%]', L, 13);
    ictx.fillStyle = '#c0392b';
    ictx.textAlign = 'right';
    ictx.fillText('pose error [m]', W - 4, 13);
    ictx.textAlign = 'left';
    function X(s) { return L + w * s / Math.max(1e-9, endT); }
    function line(values, scale, colour) {
      ictx.beginPath();
      ictx.strokeStyle = colour;
      ictx.lineWidth = 1.5;
      for (var k = 0; k < tl.t.length; ++k) {
        var px = X(tl.t[k]), py = T + h - h * values[k] / scale;
        if (k) ictx.lineTo(px, py); else ictx.moveTo(px, py);
      }
      ictx.stroke();
    }
    line(tl.coverage, 1, '#1a3c7a');
    line(tl.ape_m, apeMax, '#c0392b');
    ictx.fillStyle = '#555';
    ictx.fillText('100', 14, T + 4);
    ictx.fillText('0', 28, T + h + 4);
    ictx.fillText(apeMax.toFixed(1), W - R + 4, T + 4);
    ictx.fillText('0', W - R + 4, T + h + 4);
    ictx.fillText('0', L - 2, H - 6);
    ictx.textAlign = 'right';
    ictx.fillText(endT.toFixed(0) + ' s', L + w, H - 6);
    ictx.textAlign = 'left';
    // the cursor at t
    ictx.strokeStyle = '#000';
    ictx.lineWidth = 1;
    ictx.beginPath();
    ictx.moveTo(X(t), T);
    ictx.lineTo(X(t), T + h);
    ictx.stroke();
  }

  // ---------------------------------------------------------------- controls
  var layersDiv = document.getElementById('layers');
  LAYERS.forEach(function (l) {
    var label = document.createElement('label'), box = document.createElement('input'), key = document.createElement('span');
    box.type = 'checkbox';
    box.checked = show[l[0]];
    box.addEventListener('change', function () {
      show[l[0]] = box.checked;
      setTime(now.t, l[0] === 'floor' || l[0] === 'ceiling');
    });
    key.className = 'key';
    key.style.background = l[2];
    label.appendChild(box);
    label.appendChild(key);
    label.appendChild(document.createTextNode(l[1]));
    layersDiv.appendChild(label);
  });
  document.getElementById('title').textContent =
    D.planner + ' · ' + D.world + ' · ' + D.v_max + ' m/s · seed ' + D.seed + ' · ' + D.status +
    (D.exploration_time_s !== null ? ' at ' + D.exploration_time_s.toFixed(1) + ' s' : '');
  document.title = 'replay: ' + D.planner + ' ' + D.world + ' seed ' + D.seed;

  var playButton = document.getElementById('play'), speed = document.getElementById('speed');
  // Playback steps on a timer rather than on animation frames: the simulated time follows the
  // page's clock even when frames are slow (a software renderer) or not drawn at all.
  var playing = false, lastWall = 0;
  function tick() {
    if (!playing) return;
    var wall = window.performance.now();
    setTime(now.t + (wall - lastWall) / 1000 * Number(speed.value));
    lastWall = wall;
    if (now.t >= endT) { setPlaying(false); return; }
    window.setTimeout(tick, 40);
  }
  function setPlaying(on) {
    playing = on;
    playButton.textContent = on ? 'pause' : 'play';
    if (on) {
      if (now.t >= endT) setTime(0);
      lastWall = window.performance.now();
      window.setTimeout(tick, 40);
    }
  }
  playButton.addEventListener('click', function () { setPlaying(!playing); });
  slider.addEventListener('input', function () { setTime(Number(slider.value)); });
  window.addEventListener('keydown', function (e) {
    if (e.key === ' ' && e.target.tagName !== 'SELECT') { e.preventDefault(); setPlaying(!playing); }
  });
  controls.addEventListener('change', function () { renderer.render(scene, camera); });
  window.addEventListener('resize', function () {
    camera.aspect = window.innerWidth / window.innerHeight;
    camera.updateProjectionMatrix();
    renderer.setSize(window.innerWidth, window.innerHeight);
    renderer.render(scene, camera);
  });
  if (params.get('chrome') === '0') {
    Array.prototype.forEach.call(document.querySelectorAll('.chrome'), function (e) { e.style.display = 'none'; });
  }

  var viewSelect = document.getElementById('view-mode');
  viewSelect.addEventListener('change', function () {
    setView(viewSelect.value);
    setTime(now.t);
  });

  // ---------------------------------------------------------------- start
  resetState();
  var v0 = params.get('view');
  viewSelect.value = v0 === 'top' || v0 === 'follow' ? v0 : 'overview';
  vehicle.position.set(truth.p[0], truth.p[1], truth.p[2]);
  setView(viewSelect.value);
  var t0 = params.get('t');
  // The slider is moved the way a user moves it: its value, then an input event.
  slider.value = String(t0 === 'end' ? endT : t0 !== null ? Number(t0) : 0);
  slider.dispatchEvent(new Event('input'));
  if (['1', '2', '4', '8', '16', '32'].indexOf(params.get('speed')) >= 0) speed.value = params.get('speed');
  if (params.get('play') === '1') setPlaying(true);
})();
