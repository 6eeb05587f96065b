// The run viewer's script (view/viewer.h; docs/viewer.md). The page's data is the JSON element
// #skein-data (arrays as base64 little-endian Float32/Uint32); three.js r111 and its
// OrbitControls are inlined before this script. The page's own state (what it drew, the time
// range, markers, a frame-rate measurement) is written as JSON into #skein-state, which the
// browser test reads back (tests/view/browser_test.py). URL hash: #t=SECONDS&view=orbit|top|side
// &bench=FRAMES&play=1.
(function () {
  'use strict';
  var stateEl = document.getElementById('skein-state');
  var state = { ready: false };
  function publish() { stateEl.textContent = JSON.stringify(state); }
  function fail(msg) {
    state.ready = false;
    state.error = msg;
    publish();
    var d = document.createElement('div');
    d.id = 'error';
    d.textContent = 'The viewer cannot show this run: ' + msg;
    document.body.appendChild(d);
  }
  try {
    main();
  } catch (e) {
    fail(String(e && e.stack ? e.stack : e));
  }

  function main() {
    var D = JSON.parse(document.getElementById('skein-data').textContent);
    function bytes(b64) {
      var s = atob(b64), u = new Uint8Array(s.length);
      for (var i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
      return u.buffer;
    }
    var A = {};
    Object.keys(D.arrays).forEach(function (k) { A[k] = new Float32Array(bytes(D.arrays[k])); });
    var V = D.vehicles.length, S = A.times.length;
    var T0 = A.times[0], T1 = A.times[S - 1];
    var params = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      var p = kv.split('=');
      if (p[0]) params[decodeURIComponent(p[0])] = decodeURIComponent(p[1] || '');
    });

    // --- per-vehicle series
    var trail = [];
    for (var v = 0; v < V; v++) trail.push(new Float32Array(S * 3));
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    function grow(x, y, z) {
      lo[0] = Math.min(lo[0], x); lo[1] = Math.min(lo[1], y); lo[2] = Math.min(lo[2], z);
      hi[0] = Math.max(hi[0], x); hi[1] = Math.max(hi[1], y); hi[2] = Math.max(hi[2], z);
    }
    for (var s = 0; s < S; s++)
      for (v = 0; v < V; v++) {
        var o = (s * V + v) * 3;
        trail[v][s * 3] = A.positions[o];
        trail[v][s * 3 + 1] = A.positions[o + 1];
        trail[v][s * 3 + 2] = A.positions[o + 2];
        grow(A.positions[o], A.positions[o + 1], A.positions[o + 2]);
      }
    D.targets_m.forEach(function (t) { grow(t[0], t[1], t[2]); });
    var obstacleVerts = D.obstacles.map(function (ob) { return new Float32Array(bytes(ob.vertices)); });
    obstacleVerts.forEach(function (vs) {
      for (var i = 0; i < vs.length; i += 3) grow(vs[i], vs[i + 1], vs[i + 2]);
    });
    lo[2] = Math.min(lo[2], 0);
    var center = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
    var extent = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1);

    // --- three.js scene, z up
    THREE.Object3D.DefaultUp.set(0, 0, 1);
    var container = document.getElementById('view');
    var renderer, antialias;
    try {
      // antialiasing costs a software renderer (SwiftShader) 2-3x per frame: on for small
      // fleets, off above 30 vehicles; #aa=1 / #aa=0 force it
      antialias = params.aa === '1' || (params.aa !== '0' && D.vehicles.length <= 30);
      renderer = new THREE.WebGLRenderer({ antialias: antialias, preserveDrawingBuffer: true });
    } catch (e) {
      fail('WebGL is not available in this browser (' + e.message + ')');
      return;
    }
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(container.clientWidth, container.clientHeight);
    renderer.setClearColor(0xf4f5f7);
    container.appendChild(renderer.domElement);
    var scene = new THREE.Scene();
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    var sun = new THREE.DirectionalLight(0xffffff, 0.65);
    sun.position.set(0.4, -0.7, 1.0);
    scene.add(sun);
    var grid = new THREE.GridHelper(Math.ceil(extent * 1.4), 28, 0xb8bcc4, 0xdadde2);
    grid.rotation.x = Math.PI / 2;
    grid.position.set(center.x, center.y, 0);
    scene.add(grid);

    function vehicleColor(i) { return new THREE.Color().setHSL((i * 0.618034) % 1, 0.75, 0.45); }

    // Few draw calls whatever the fleet (a software WebGL pays ~1-3 ms per call): the known
    // obstacles are one mesh and their edges one set of lines, the vehicles one mesh whose
    // vertices move, the trails one set of segments stored time-major so that one draw range
    // shows every trail up to now, the targets one mesh.
    function merged(parts) {  // parts: [{pos: Float32Array, idx: Uint32Array|null}]
      var nPos = 0, nIdx = 0;
      parts.forEach(function (q) { nPos += q.pos.length; nIdx += q.idx ? q.idx.length : q.pos.length / 3; });
      var pos = new Float32Array(nPos), idx = new Uint32Array(nIdx), o = 0, k = 0;
      parts.forEach(function (q) {
        pos.set(q.pos, o);
        var base = o / 3, n = q.idx ? q.idx.length : q.pos.length / 3;
        for (var i = 0; i < n; i++) idx[k++] = base + (q.idx ? q.idx[i] : i);
        o += q.pos.length;
      });
      var g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
      g.setIndex(new THREE.BufferAttribute(idx, 1));
      g.computeVertexNormals();
      return g;
    }
    // obstacles: their meshes (scene.json), flat shaded with their edges; pop-ups faint until
    // the fleet first detected them
    var popups = [], triangleCount = 0, known = [], edges = [];
    D.obstacles.forEach(function (ob, i) {
      var idx = new Uint32Array(bytes(ob.triangles));
      triangleCount += idx.length / 3;
      if (idx.length === 0) return;
      var part = { pos: obstacleVerts[i], idx: idx };
      edges.push({ pos: new THREE.EdgesGeometry(merged([part]), 25).attributes.position.array, idx: null });
      if (!ob.popup) { known.push(part); return; }
      var m = new THREE.MeshPhongMaterial({ color: 0xe08a2c, flatShading: true, transparent: true,
        opacity: 0.25, side: THREE.DoubleSide });
      scene.add(new THREE.Mesh(merged([part]), m));
      popups.push({ material: m, at: ob.detected_s });
    });
    if (known.length)
      // opaque: one merged transparent mesh would be drawn in one order, wrong from most views
      scene.add(new THREE.Mesh(merged(known), new THREE.MeshPhongMaterial({ color: 0x8a93a3,
        flatShading: true, side: THREE.DoubleSide })));
    if (edges.length) {
      var eg = new THREE.BufferGeometry();
      var ep = merged(edges).attributes.position.array;
      eg.setAttribute('position', new THREE.BufferAttribute(ep, 3));
      scene.add(new THREE.LineSegments(eg, new THREE.LineBasicMaterial({ color: 0x3b4250,
        transparent: true, opacity: 0.6 })));
    }

    // targets
    if (D.targets_m.length) {
      var tgeo = new THREE.OctahedronBufferGeometry(Math.max(extent / 120, 0.08)).attributes.position.array;
      scene.add(new THREE.Mesh(merged(D.targets_m.map(function (t) {
        var q = new Float32Array(tgeo.length);
        for (var i = 0; i < q.length; i++) q[i] = tgeo[i] + t[i % 3];
        return { pos: q, idx: null };
      })), new THREE.MeshPhongMaterial({ color: 0x1a9e3a, flatShading: true })));
    }

    // vehicles: one mesh of V spheres (vertex colours), moved by rewriting its vertices
    var sph = V > 20 ? new THREE.SphereBufferGeometry(1, 8, 6) : new THREE.SphereBufferGeometry(1, 12, 8);
    var sphPos = sph.attributes.position.array, sphIdx = sph.index.array, nSph = sphPos.length / 3;
    var vehicleRadius = [];
    var vparts = [];
    for (v = 0; v < V; v++) {
      vehicleRadius.push(Math.max(D.radius_m[v], extent / (V > 20 ? 250 : 120)));
      vparts.push({ pos: sphPos, idx: sphIdx });
    }
    var fleetGeom = merged(vparts);
    var fleetNormals = new Float32Array(V * sphPos.length);
    var fleetColors = new Float32Array(V * sphPos.length);
    for (v = 0; v < V; v++) {
      var vc = vehicleColor(v);
      fleetNormals.set(sph.attributes.normal.array, v * sphPos.length);
      for (var i3 = 0; i3 < nSph; i3++) {
        fleetColors[(v * nSph + i3) * 3] = vc.r;
        fleetColors[(v * nSph + i3) * 3 + 1] = vc.g;
        fleetColors[(v * nSph + i3) * 3 + 2] = vc.b;
      }
    }
    fleetGeom.setAttribute('normal', new THREE.BufferAttribute(fleetNormals, 3));
    fleetGeom.setAttribute('color', new THREE.BufferAttribute(fleetColors, 3));
    var fleet = new THREE.Mesh(fleetGeom, new THREE.MeshPhongMaterial({ vertexColors: THREE.VertexColors }));
    fleet.frustumCulled = false;
    scene.add(fleet);
    function placeVehicle(veh, q) {
      var a = fleetGeom.attributes.position.array, r = vehicleRadius[veh], o = veh * sphPos.length;
      for (var i = 0; i < sphPos.length; i += 3) {
        a[o + i] = q[0] + r * sphPos[i];
        a[o + i + 1] = q[1] + r * sphPos[i + 1];
        a[o + i + 2] = q[2] + r * sphPos[i + 2];
      }
    }
    // trails: segment (s, s+1) of every vehicle, time-major, vertex colours; drawn through every
    // trailStride-th sample so that the whole fleet's trails stay under ~60 000 segments (fleet100
    // × 30 s: every 2nd of 1201 samples; the vehicles themselves move on every sample)
    var trailStride = Math.max(1, Math.ceil((S - 1) * V / 60000));
    var trailKnots = [];
    for (s = 0; s < S; s += trailStride) trailKnots.push(s);
    if (trailKnots[trailKnots.length - 1] !== S - 1) trailKnots.push(S - 1);
    var nSeg = trailKnots.length - 1;
    var trailPos = new Float32Array(Math.max(1, nSeg * V * 6)), trailCol = new Float32Array(trailPos.length);
    for (var kk = 0; kk < nSeg; kk++)
      for (v = 0; v < V; v++) {
        var tc = vehicleColor(v), to = (kk * V + v) * 6;
        for (var e2 = 0; e2 < 2; e2++)
          for (var ax2 = 0; ax2 < 3; ax2++) {
            trailPos[to + e2 * 3 + ax2] = trail[v][trailKnots[kk + e2] * 3 + ax2];
            trailCol[to + e2 * 3 + ax2] = ax2 === 0 ? tc.r : ax2 === 1 ? tc.g : tc.b;
          }
      }
    function trailSegmentsUpTo(s0) {  // segments whose end sample is at or before s0
      var a = 0, z = nSeg;
      while (a < z) {
        var mid = (a + z) >> 1;
        if (trailKnots[mid + 1] <= s0) a = mid + 1; else z = mid;
      }
      return a;
    }
    var trailGeom = new THREE.BufferGeometry();
    trailGeom.setAttribute('position', new THREE.BufferAttribute(trailPos, 3));
    trailGeom.setAttribute('color', new THREE.BufferAttribute(trailCol, 3));
    var trails = new THREE.LineSegments(trailGeom, new THREE.LineBasicMaterial({
      vertexColors: THREE.VertexColors, transparent: true, opacity: 0.8 }));
    trails.frustumCulled = false;
    scene.add(trails);

    // plans: per vehicle, its plans in time order; one LineSegments for all plans, one for all
    // hover boxes, refilled when the time moves
    var P = A.plan_at.length, plansOf = [];
    for (v = 0; v < V; v++) plansOf.push([]);
    var maxPoints = 1;
    for (var p = 0; p < P; p++) {
      plansOf[A.plan_vehicle[p]].push(p);
      maxPoints = Math.max(maxPoints, A.plan_count[p]);
    }
    function segmentsBuffer(n, dashed) {
      var g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(n * 3), 3));
      g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(n * 3), 3));
      g.setDrawRange(0, 0);
      var l = new THREE.LineSegments(g, dashed
        ? new THREE.LineDashedMaterial({ vertexColors: THREE.VertexColors, dashSize: extent / 150,
          gapSize: extent / 200 })
        : new THREE.LineBasicMaterial({ vertexColors: THREE.VertexColors }));
      l.frustumCulled = false;
      scene.add(l);
      return l;
    }
    // plans dashed (trails are solid)
    var planLines = segmentsBuffer(V * (maxPoints - 1) * 2 + 2, true);
    var boxLines = segmentsBuffer(V * 24 + 2);
    var kickLines = segmentsBuffer(Math.max(2, A.kick_at.length * 2));

    // crash and collision marks, at the vehicle's position at the time
    var markGeom = { crash: new THREE.OctahedronBufferGeometry(Math.max(extent / 70, 0.12)),
                     collision: new THREE.TetrahedronBufferGeometry(Math.max(extent / 110, 0.08)) };
    var markMat = { crash: new THREE.MeshBasicMaterial({ color: 0xe01010 }),
                    collision: new THREE.MeshBasicMaterial({ color: 0xd020d0 }) };
    var marks = D.marks.map(function (mk) {
      var m = new THREE.Mesh(markGeom[mk.kind], markMat[mk.kind]);
      var q = positionAt(mk.vehicle, mk.time_s);
      m.position.set(q[0], q[1], q[2]);
      scene.add(m);
      return { mesh: m, kind: mk.kind, at: mk.time_s };
    });

    // --- time
    function sampleAt(t) {  // the last sample at or before t
      var a = 0, z = S - 1;
      if (t <= A.times[0]) return 0;
      while (a < z) {
        var mid = (a + z + 1) >> 1;
        if (A.times[mid] <= t) a = mid; else z = mid - 1;
      }
      return a;
    }
    function positionAt(veh, t) {
      var s0 = sampleAt(t), s1 = Math.min(S - 1, s0 + 1);
      var f = s1 > s0 ? Math.min(1, Math.max(0, (t - A.times[s0]) / (A.times[s1] - A.times[s0]))) : 0;
      var a = trail[veh], out = [0, 0, 0];
      for (var k = 0; k < 3; k++) out[k] = a[s0 * 3 + k] + f * (a[s1 * 3 + k] - a[s0 * 3 + k]);
      return out;
    }
    function lastBefore(list, arr, t) {  // the last index of list with arr[index] <= t, or -1
      var a = 0, z = list.length - 1, best = -1;
      while (a <= z) {
        var mid = (a + z) >> 1;
        if (arr[list[mid]] <= t + 1e-9) { best = mid; a = mid + 1; } else z = mid - 1;
      }
      return best < 0 ? -1 : list[best];
    }
    var solvesOf = [], fleetSolves = [];
    for (v = 0; v < V; v++) solvesOf.push([]);
    for (var k = 0; k < A.solve_at.length; k++) {
      if (A.solve_vehicle[k] < 0) fleetSolves.push(k); else solvesOf[A.solve_vehicle[k]].push(k);
    }

    var crashedAt = [];
    for (v = 0; v < V; v++) crashedAt.push(Infinity);
    D.marks.forEach(function (mk) {
      if (mk.kind === 'crash') crashedAt[mk.vehicle] = Math.min(crashedAt[mk.vehicle], mk.time_s);
    });
    var now = T0, visible = { plans: 0, boxes: 0, kicks: 0, crash: 0, collision: 0 };
    var showPlans = true, showTrails = true;
    function setTime(t) {
      now = Math.min(T1, Math.max(T0, t));
      var s0 = sampleAt(now);
      for (var veh = 0; veh < V; veh++) placeVehicle(veh, positionAt(veh, now));
      fleetGeom.attributes.position.needsUpdate = true;
      trailGeom.setDrawRange(0, trailSegmentsUpTo(s0) * V * 2);
      trails.visible = showTrails;
      // plans and hover boxes in force now: each vehicle's latest plan, while it lasts
      var pp = planLines.geometry.attributes.position.array, pc = planLines.geometry.attributes.color.array;
      var bp = boxLines.geometry.attributes.position.array, bc = boxLines.geometry.attributes.color.array;
      var np = 0, nb = 0;
      visible.plans = 0;
      visible.boxes = 0;
      for (veh = 0; veh < V && showPlans; veh++) {
        var pl = lastBefore(plansOf[veh], A.plan_at, now);
        if (pl < 0 || crashedAt[veh] <= now) continue;  // a wreck's last plan is not flown
        var first = A.plan_first[pl], count = A.plan_count[pl];
        if (A.plan_t[first + count - 1] < now) continue;
        var col = vehicleColor(veh);
        visible.plans++;
        for (var i = 0; i + 1 < count; i++)
          for (var e = 0; e < 2; e++) {
            var src = (first + i + e) * 3;
            pp[np * 3] = A.plan_points[src]; pp[np * 3 + 1] = A.plan_points[src + 1]; pp[np * 3 + 2] = A.plan_points[src + 2];
            pc[np * 3] = col.r; pc[np * 3 + 1] = col.g; pc[np * 3 + 2] = col.b;
            np++;
          }
        var h = A.plan_hover[pl];
        if (h > 0) {
          visible.boxes++;
          var end = (first + count - 1) * 3;
          var cx = A.plan_points[end], cy = A.plan_points[end + 1], cz = A.plan_points[end + 2];
          var hz = D.dims === 3 ? h : 0;
          // the box's 12 edges (planar: the square at the altitude, drawn twice)
          var cs = [];
          for (var cc = 0; cc < 8; cc++)
            cs.push([cx + (cc & 1 ? h : -h), cy + (cc & 2 ? h : -h), cz + (cc & 4 ? hz : -hz)]);
          var edges = [0, 1, 1, 3, 3, 2, 2, 0, 4, 5, 5, 7, 7, 6, 6, 4, 0, 4, 1, 5, 2, 6, 3, 7];
          for (var ee = 0; ee < 24; ee++) {
            var cpt = cs[edges[ee]];
            bp[nb * 3] = cpt[0]; bp[nb * 3 + 1] = cpt[1]; bp[nb * 3 + 2] = cpt[2];
            bc[nb * 3] = col.r; bc[nb * 3 + 1] = col.g; bc[nb * 3 + 2] = col.b;
            nb++;
          }
        }
      }
      planLines.geometry.setDrawRange(0, np);
      planLines.geometry.attributes.position.needsUpdate = true;
      planLines.geometry.attributes.color.needsUpdate = true;
      planLines.computeLineDistances();
      boxLines.geometry.setDrawRange(0, nb);
      boxLines.geometry.attributes.position.needsUpdate = true;
      boxLines.geometry.attributes.color.needsUpdate = true;
      // kicks of the last 0.6 s: an orange stroke from the vehicle along the kick, 4× its length
      var kp = kickLines.geometry.attributes.position.array, kc = kickLines.geometry.attributes.color.array;
      var nk = 0;
      visible.kicks = 0;
      for (k = 0; k < A.kick_at.length; k++) {
        if (A.kick_at[k] > now || A.kick_at[k] < now - 0.6) continue;
        var kq = positionAt(A.kick_vehicle[k], A.kick_at[k]);
        for (e = 0; e < 2; e++) {
          for (var ax = 0; ax < 3; ax++) kp[nk * 3 + ax] = kq[ax] + e * 4 * A.kick[k * 3 + ax];
          kc[nk * 3] = 1.0; kc[nk * 3 + 1] = 0.5; kc[nk * 3 + 2] = 0.0;
          nk++;
        }
        visible.kicks++;
      }
      kickLines.geometry.setDrawRange(0, nk);
      kickLines.geometry.attributes.position.needsUpdate = true;
      kickLines.geometry.attributes.color.needsUpdate = true;
      visible.crash = 0;
      visible.collision = 0;
      marks.forEach(function (m) {
        m.mesh.visible = m.at <= now + 1e-9;
        if (m.mesh.visible) visible[m.kind]++;
      });
      popups.forEach(function (pu) {
        var on = pu.at >= 0 && pu.at <= now;
        pu.material.opacity = on ? 0.85 : 0.25;
      });
      slider.value = String((now - T0) / Math.max(T1 - T0, 1e-9));
      timeEl.textContent = now.toFixed(2) + ' s / ' + T1.toFixed(2) + ' s (tick ' +
        Math.floor(now / D.tick_s + 1e-9) + ')';
    }

    // --- the per-vehicle table at the current time
    var tableEl = document.getElementById('table');
    var rows = [];
    (function () {
      var t = document.createElement('table');
      t.innerHTML = '<thead><tr><th>vehicle</th><th title="FCL clearance to the nearest obstacle ' +
        'or vehicle, m">clear. m</th><th title="formation error, m">form. err m</th>' +
        '<th title="duration of the latest solve, ms">solve ms</th></tr></thead>';
      var tb = document.createElement('tbody');
      for (var veh = 0; veh < V; veh++) {
        var tr = document.createElement('tr');
        var sw = '<span class="sw" style="background:#' + vehicleColor(veh).getHexString() + '"></span>';
        tr.innerHTML = '<td>' + sw + '</td><td></td><td></td><td></td>';
        tr.firstChild.appendChild(document.createTextNode(D.vehicles[veh]));
        tb.appendChild(tr);
        rows.push(tr.children);
      }
      t.appendChild(tb);
      tableEl.appendChild(t);
    })();
    function fmt(x, d) { return isFinite(x) ? x.toFixed(d) : (x > 0 ? '> 5 m' : '–'); }
    function updateTable() {
      var s0 = sampleAt(now);
      for (var veh = 0; veh < V; veh++) {
        var c = A.clearance[s0 * V + veh];
        rows[veh][1].textContent = fmt(c, 3);
        rows[veh][1].className = c < 0 ? 'bad' : '';
        rows[veh][2].textContent = fmt(A.formation_error[s0 * V + veh], 3);
        var sv = lastBefore(solvesOf[veh].length ? solvesOf[veh] : fleetSolves, A.solve_at, now);
        rows[veh][3].textContent = sv < 0 ? '–' : (1000 * A.solve_time[sv]).toFixed(1) +
          (A.solve_ok[sv] ? '' : ' (failed)');
        rows[veh][3].className = sv >= 0 && !A.solve_ok[sv] ? 'bad' : '';
      }
    }

    // --- camera and controls
    var camera = new THREE.PerspectiveCamera(40, container.clientWidth / container.clientHeight,
      extent / 2000, extent * 50);
    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    var userMoved = false;
    controls.addEventListener('start', function () { userMoved = true; });
    controls.target.copy(center);
    var view = 'orbit';
    // the camera distance that fits the scene's box (the table covers the right 350 px)
    function fitDistance(w, h) {
      var tanHalf = Math.tan(camera.fov * Math.PI / 360), aspect = Math.max(0.3, camera.aspect);
      return 1.2 * Math.max(h / 2 / tanHalf, w / 2 / tanHalf / aspect);
    }
    function setView(name) {
      view = name;
      var dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
      if (name === 'top') {
        camera.up.set(0, 1, 0);
        camera.position.set(center.x, center.y - 1e-4 * extent, hi[2] + fitDistance(dx, dy));
      } else if (name === 'side') {
        camera.up.set(0, 0, 1);
        camera.position.set(center.x, lo[1] - fitDistance(dx, Math.max(dz, 0.25 * dx)), center.z);
      } else {
        camera.up.set(0, 0, 1);
        // the bounding sphere in view
        var d = 0.85 * 0.5 * Math.sqrt(dx * dx + dy * dy + dz * dz) / Math.sin(camera.fov * Math.PI / 360);
        var dir = new THREE.Vector3(-0.55, -0.8, D.dims === 3 ? 0.55 : 0.75).normalize();
        camera.position.copy(center).addScaledVector(dir, d);
      }
      controls.target.copy(center);
      camera.lookAt(center);
      controls.update();
    }
    document.querySelectorAll('button[data-view]').forEach(function (b) {
      b.addEventListener('click', function () {
        userMoved = false;
        setView(b.getAttribute('data-view'));
        draw();
      });
    });

    // --- UI
    var slider = document.getElementById('slider'), timeEl = document.getElementById('time');
    var playBtn = document.getElementById('play'), speedSel = document.getElementById('speed');
    var playing = false, lastFrame = 0, tableAt = 0;
    slider.addEventListener('input', function () {
      setTime(T0 + parseFloat(slider.value) * (T1 - T0));
      updateTable();
      draw();
    });
    playBtn.addEventListener('click', function () {
      playing = !playing;
      if (playing && now >= T1) setTime(T0);
      playBtn.textContent = playing ? 'pause' : 'play';
      lastFrame = performance.now();
    });
    document.getElementById('showplans').addEventListener('change', function (e) {
      showPlans = e.target.checked; setTime(now); draw();
    });
    document.getElementById('showtrails').addEventListener('change', function (e) {
      showTrails = e.target.checked; setTime(now); draw();
    });
    document.getElementById('legend').innerHTML =
      '<span style="color:#e01010">◆ crash</span> <span style="color:#d020d0">▲ collision</span> ' +
      '<span style="color:#ff8000">— kick ×4</span> <span style="color:#1a9e3a">◆ target</span> ' +
      '<span style="color:#e08a2c">■ pop-up (faint until detected)</span> · dashed: plans, ' +
      'squares/boxes: hover boxes · drag: orbit, wheel: zoom, right-drag: pan';
    window.addEventListener('resize', function () {
      camera.aspect = container.clientWidth / container.clientHeight;
      camera.updateProjectionMatrix();
      renderer.setSize(container.clientWidth, container.clientHeight);
      // refit the camera unless the user moved it (a screenshot resizes the window after load)
      if (!userMoved) setView(view);
      draw();
    });
    function draw() { renderer.render(scene, camera); }
    var frames = 0, fpsFrom = performance.now();
    function loop(ts) {
      if (playing) {
        setTime(now + (ts - lastFrame) / 1000 * parseFloat(speedSel.value));
        if (now >= T1) { playing = false; playBtn.textContent = 'play'; }
        if (ts - tableAt > 200) { updateTable(); tableAt = ts; }
      }
      lastFrame = ts;
      controls.update();
      draw();
      frames++;
      if (ts - fpsFrom > 1000) {
        state.fps_interactive = Math.round(frames * 1000 / (ts - fpsFrom));
        frames = 0;
        fpsFrom = ts;
        publish();
      }
      requestAnimationFrame(loop);
    }

    // --- start: the time and view from the URL, one frame drawn, the state published
    if (params.trails === '0') { showTrails = false; document.getElementById('showtrails').checked = false; }
    if (params.plans === '0') { showPlans = false; document.getElementById('showplans').checked = false; }
    setView(params.view === 'top' || params.view === 'side' ? params.view : 'orbit');
    setTime(params.t !== undefined ? parseFloat(params.t) : T0);
    updateTable();
    draw();
    var gl = renderer.getContext();
    state = {
      ready: true,
      title: D.title,
      vehicles: V,
      obstacles: D.obstacles.length,
      obstacle_triangles: triangleCount,
      samples: S,
      t_begin: T0,
      t_end: T1,
      t: now,
      view: view,
      plans_total: P,
      plans_visible: visible.plans,
      hover_boxes_visible: visible.boxes,
      kicks_total: A.kick_at.length,
      kicks_visible: visible.kicks,
      crash_markers: marks.filter(function (m) { return m.kind === 'crash'; }).length,
      crash_markers_visible: visible.crash,
      collision_markers: marks.filter(function (m) { return m.kind === 'collision'; }).length,
      collision_markers_visible: visible.collision,
      table_rows: rows.length,
      webgl_renderer: String(gl.getParameter(gl.RENDERER)),
      antialias: antialias,
      trail_stride: trailStride
    };
    // bench=N: N frames of the whole run (time moved, scene updated, drawn, and the GPU waited
    // for by a one-pixel read), timed: the frame rate of playback on this machine
    var nBench = parseInt(params.bench || '0', 10);
    if (nBench > 0) {
      var px = new Uint8Array(4), t0 = performance.now();
      var msUpdate = 0;
      for (var f = 0; f < nBench; f++) {
        var tu = performance.now();
        setTime(T0 + (T1 - T0) * (f + 1) / nBench);
        if (f % 10 === 0) updateTable();
        msUpdate += performance.now() - tu;
        draw();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
      }
      var ms = performance.now() - t0;
      state.bench = { frames: nBench, ms: Math.round(ms), ms_update: Math.round(msUpdate),
        fps: Math.round(10 * nBench * 1000 / ms) / 10,
        width_px: renderer.domElement.width, height_px: renderer.domElement.height };
      setTime(params.t !== undefined ? parseFloat(params.t) : T0);
      updateTable();
      draw();
    }
    publish();
    if (params.play === '1') { playing = true; playBtn.textContent = 'pause'; }
    lastFrame = performance.now();
    requestAnimationFrame(loop);
  }
})();
