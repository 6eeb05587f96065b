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
    var renderer;
    try {
      renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    } catch (e) {
      fail('WebGL is not available in this browser (' + e.message + ')');
      return;
    }
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(window.innerWidth, window.innerHeight);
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

    // obstacles: their meshes (scene.json), flat shaded with their edges; pop-ups faint until
    // the fleet first detected them
    var popups = [], triangleCount = 0;
    D.obstacles.forEach(function (ob, i) {
      var idx = new Uint32Array(bytes(ob.triangles));
      triangleCount += idx.length / 3;
      if (idx.length === 0) return;
      var g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(obstacleVerts[i], 3));
      g.setIndex(new THREE.BufferAttribute(idx, 1));
      g.computeVertexNormals();
      var m = new THREE.MeshPhongMaterial({ color: ob.popup ? 0xe08a2c : 0x8a93a3, flatShading: true,
        transparent: true, opacity: ob.popup ? 0.25 : 0.9, side: THREE.DoubleSide });
      var mesh = new THREE.Mesh(g, m);
      scene.add(mesh);
      scene.add(new THREE.LineSegments(new THREE.EdgesGeometry(g, 25),
        new THREE.LineBasicMaterial({ color: 0x3b4250, transparent: true, opacity: 0.6 })));
      if (ob.popup) popups.push({ material: m, at: ob.detected_s });
    });

    // targets
    var targetGeom = new THREE.OctahedronBufferGeometry(Math.max(extent / 120, 0.08));
    D.targets_m.forEach(function (t) {
      var m = new THREE.Mesh(targetGeom, new THREE.MeshPhongMaterial({ color: 0x1a9e3a }));
      m.position.set(t[0], t[1], t[2]);
      scene.add(m);
    });

    // vehicles and trails
    var sphere = new THREE.SphereBufferGeometry(1, 16, 10);
    var bodies = [], trails = [];
    for (v = 0; v < V; v++) {
      var c = vehicleColor(v);
      var b = new THREE.Mesh(sphere, new THREE.MeshPhongMaterial({ color: c }));
      var r = Math.max(D.radius_m[v], extent / 400);
      b.scale.set(r, r, r);
      scene.add(b);
      bodies.push(b);
      var tg = new THREE.BufferGeometry();
      tg.setAttribute('position', new THREE.BufferAttribute(trail[v], 3));
      var tl = new THREE.Line(tg, new THREE.LineBasicMaterial({ color: c, transparent: true, opacity: 0.8 }));
      tl.frustumCulled = false;
      scene.add(tl);
      trails.push(tl);
    }

    // plans: per vehicle, its plans in time order; one LineSegments for all plans, one for all
    // hover boxes, refilled when the time moves
    var P = A.plan_at.length, plansOf = [];
    for (v = 0; v < V; v++) plansOf.push([]);
    var maxPoints = 1;
    for (var p = 0; p < P; p++) {
      plansOf[A.plan_vehicle[p]].push(p);
      maxPoints = Math.max(maxPoints, A.plan_count[p]);
    }
    function segmentsBuffer(n) {
      var g = new THREE.BufferGeometry();
      g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(n * 3), 3));
      g.setAttribute('color', new THREE.BufferAttribute(new Float32Array(n * 3), 3));
      g.setDrawRange(0, 0);
      var l = new THREE.LineSegments(g, new THREE.LineBasicMaterial({ vertexColors: THREE.VertexColors }));
      l.frustumCulled = false;
      scene.add(l);
      return l;
    }
    var planLines = segmentsBuffer(V * (maxPoints - 1) * 2 + 2);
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

    var now = T0, visible = { plans: 0, boxes: 0, kicks: 0, crash: 0, collision: 0 };
    var showPlans = true, showTrails = true;
    function setTime(t) {
      now = Math.min(T1, Math.max(T0, t));
      var s0 = sampleAt(now);
      for (var veh = 0; veh < V; veh++) {
        var q = positionAt(veh, now);
        bodies[veh].position.set(q[0], q[1], q[2]);
        trails[veh].geometry.setDrawRange(0, s0 + 1);
        trails[veh].visible = showTrails;
      }
      // plans and hover boxes in force now: each vehicle's latest plan, while it lasts
      var pp = planLines.geometry.attributes.position.array, pc = planLines.geometry.attributes.color.array;
      var bp = boxLines.geometry.attributes.position.array, bc = boxLines.geometry.attributes.color.array;
      var np = 0, nb = 0;
      visible.plans = 0;
      visible.boxes = 0;
      for (veh = 0; veh < V && showPlans; veh++) {
        var pl = lastBefore(plansOf[veh], A.plan_at, now);
        if (pl < 0) continue;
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
      t.innerHTML = '<thead><tr><th>vehicle</th><th>clearance m</th><th>formation error m</th>' +
        '<th>last solve ms</th></tr></thead>';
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
    var camera = new THREE.PerspectiveCamera(40, window.innerWidth / window.innerHeight,
      extent / 2000, extent * 50);
    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    controls.target.copy(center);
    var view = 'orbit';
    function setView(name) {
      view = name;
      var R = extent * 1.25;
      if (name === 'top') {
        camera.up.set(0, 1, 0);
        camera.position.set(center.x, center.y - 1e-3 * R, center.z + 1.9 * R);
      } else if (name === 'side') {
        camera.up.set(0, 0, 1);
        camera.position.set(center.x, center.y - 2.0 * R, center.z + 0.05 * R);
      } else {
        camera.up.set(0, 0, 1);
        camera.position.set(center.x - 0.9 * R, center.y - 1.3 * R, center.z + (D.dims === 3 ? 0.8 : 1.2) * R);
      }
      controls.target.copy(center);
      camera.lookAt(center);
      controls.update();
    }
    document.querySelectorAll('button[data-view]').forEach(function (b) {
      b.addEventListener('click', function () { setView(b.getAttribute('data-view')); draw(); });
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
      '<span style="color:#e08a2c">■ pop-up (faint until detected)</span> · thin lines: plans, ' +
      'squares/boxes: hover boxes · drag: orbit, wheel: zoom, right-drag: pan';
    window.addEventListener('resize', function () {
      camera.aspect = window.innerWidth / window.innerHeight;
      camera.updateProjectionMatrix();
      renderer.setSize(window.innerWidth, window.innerHeight);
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
      webgl_renderer: String(gl.getParameter(gl.RENDERER))
    };
    // bench=N: N frames of the whole run (time moved, scene updated, drawn, and the GPU waited
    // for by a one-pixel read), timed: the frame rate of playback on this machine
    var nBench = parseInt(params.bench || '0', 10);
    if (nBench > 0) {
      var px = new Uint8Array(4), t0 = performance.now();
      for (var f = 0; f < nBench; f++) {
        setTime(T0 + (T1 - T0) * (f + 1) / nBench);
        if (f % 10 === 0) updateTable();
        draw();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
      }
      var ms = performance.now() - t0;
      state.bench = { frames: nBench, ms: Math.round(ms), fps: Math.round(10 * nBench * 1000 / ms) / 10 };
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
