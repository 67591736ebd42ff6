# The project's entry points, in the style of Blender's own GNUmakefile:
#   make deps   install the Debian packages the project needs (apt-get only)
#   make        configure and build into build/
#   make test   deps + build + every test (CTest: GoogleTest and pytest), then (root) test-blenders
#   make check  deps + build + the unit tier only (ctest -L '^unit$': no Blender, browser, EGL or Mitsuba)
#   make demo   deps + build + the main job: the bunny and the head with the fit, small
#   make demo-full  the classic scenes at publication quality, and the character (close-up, full body)
#   make bench  deps + build + the benchmarks (Google Benchmark, numpy ratio)
#   make addon  deps + build + dist/: oss_material-VERSION.zip, the add-on for Blender 3.4, and
#               (root) oss_material-VERSION-extension.zip, the extension for Blender 4.2 and later
#   make docs-images  deps + build + docs/scene_lit_character.png and docs/threejs.png, the README's pictures,
#                and docs/preset_grid.png, every calibrated preset against path traced (oss_compare.preset_grid)
#   make readme  deps + build + the generated tables of docs/parameters.md (plugin/readme_tables.py)
#   make assets  deps + the module + BUILD_DIR/assets, the asset library of the presets with
#                EEVEE previews (tools/make_assets.py; `make addon` then carries it)
#   make screenshots  the README's pictures of the panel, the node and the Asset Browser
#                (docs/ui_*.png; tools/screenshots.py in Blender under Xvfb)
#   make test-blenders  the smoke render, a tiny oss-compare and the Blender tests on Blender
#                       4.3 and 5.2 (root; cached Debian chroots, tools/blender-chroot; run by
#                       make test as root)
# Variables: BUILD_DIR (default build), BUILD_TYPE (default Release), JOBS (the build's),
# TEST_JOBS (the host's CTest, default JOBS), CHROOT_TEST_JOBS (each chroot's CTest, default 1).

BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# As many tests as cores: a Blender test's Cycles and llvmpipe threads take
# every core, and more tests at once than cores cost time in threads that
# wait on each other (docs/development.md, "Tests": measured on 2 cores).
TEST_JOBS ?= $(JOBS)
# The two chroots run side by side, one test at a time each: two Blenders
# on the cores, as on the host (docs/development.md, "Tests").
CHROOT_TEST_JOBS ?= 1
# Debian's Python: the one Blender embeds, with Debian's numpy and pytest.
PYTHON := /usr/bin/python3

# Each package and why: see README.md, "Dependencies".
DEB_PACKAGES := cmake make g++ pkg-config libglm-dev pybind11-dev python3-dev python3-numpy \
                python3-pytest libgtest-dev libbenchmark-dev libopencolorio-dev \
                glslang-tools spirv-tools libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri python3-venv \
                blender xvfb xauth python3-openimageio python3-matplotlib python3-skimage libembree-dev python3-dask python3-distributed libceres-dev nlohmann-json3-dev clang-format ccache \
                chromium

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
IS_ROOT := $(shell [ "$$(id -u)" = 0 ] && echo yes)

.PHONY: all deps build check test demo demo-full bench addon docs-images readme presets test-blenders clean assets screenshots

all: build

deps:
	@missing=""; \
	for p in $(DEB_PACKAGES); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing Debian packages:$$missing"; \
	  $(SUDO) apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends $$missing; \
	else \
	  echo "make deps: all Debian packages present"; \
	fi
# The npm packages of web/ (three, puppeteer-core) from its lockfile, with the machine's
# Node.js and npm; puppeteer-core downloads no browser (the tests use Debian's chromium).
	@if [ ! -f web/node_modules/.package-lock.json ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then \
	  echo "make deps: npm ci in web/ (three, puppeteer-core)"; \
	  if ! command -v npm > /dev/null; then \
	    echo "make deps: npm not found (Node.js's npm): the three.js test will be skipped"; \
	  elif ! (cd web && PUPPETEER_SKIP_DOWNLOAD=1 npm ci --prefer-offline --no-audit --no-fund); then \
	    echo "make deps: npm ci in web/ failed (no npm registry and no cached packages?): the three.js test will be skipped"; \
	  fi; \
	else \
	  echo "make deps: web/node_modules up to date"; \
	fi

# The virtual environment .venv (tools/venv-requirements.txt: iadpython, mitsuba, ruff),
# made from Debian's Python with its site packages; remade when the list changes.
# Without PyPI it is a printed skip of the tests that need it, not a failed make deps.
	@if [ ! -f .venv/.installed ] || [ tools/venv-requirements.txt -nt .venv/.installed ]; then \
	  echo "make deps: pip install into .venv (tools/venv-requirements.txt)"; \
	  if $(PYTHON) -m venv --system-site-packages .venv && \
	     .venv/bin/pip install -q --disable-pip-version-check -r tools/venv-requirements.txt; then \
	    touch .venv/.installed; \
	  else \
	    echo "make deps: pip install into .venv failed (no PyPI?): the slab, Mitsuba and lint checks will be skipped"; \
	  fi; \
	else \
	  echo "make deps: .venv up to date"; \
	fi

$(BUILD_DIR)/CMakeCache.txt:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DOSS_PYTHON=$(PYTHON)

build: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j $(JOBS)

# Every test on the host (Blender 3.4 among them), then, as root, the Blender
# tests on 4.3 and 5.2 (test-blenders, the two chroots side by side). Each
# Blender group's count is printed.
test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(TEST_JOBS); status=$$?; \
	  $(CURDIR)/tools/test-counts . '^blender\.' --label "host $$(blender --version 2>/dev/null | head -n1): "; \
	  exit $$status
ifeq ($(IS_ROOT),yes)
	@$(MAKE) --no-print-directory test-blenders
else
	@echo "make test: skipped test-blenders (Blender 4.3 and 5.2): tools/blender-chroot needs root" \
	  "(debootstrap, chroot, mount); run 'sudo make test-blenders'"
endif

# The unit tier (docs/development.md, "Test tiers"): the tests labelled unit,
# which start no Blender, browser, EGL context or Mitsuba and take seconds each.
check: build
	cd $(BUILD_DIR) && ctest -L '^unit$$' --output-on-failure -j $(TEST_JOBS)

# The main job: where OSS wins, on the classic subsurface scenes. The bunny
# (marble) and the head (Skin1), each against its path-traced ground truth
# (kept in out/reference-cache: the first run renders it), EEVEE: the
# scene-lit models, the paper's OSS (oss-exact) and Principled with
# subsurface, with --fit on frames 1, 41 and 81 and frames 21, 61 (back-lit)
# and 101 held out, small (192x108, references at 128 samples), and the reference of back-lit frame 41
# cross-checked with Mitsuba 3 (--mitsuba-frame: 96x54, 4 seeds of 128 samples in both renderers,
# oss_compare.crosscheck). Writes
# docs/fit_bunny.png and docs/fit_head.png (the held-out back-lit frames) and
# docs/fidelity_bunny.png, docs/fidelity_head.png (object error against EEVEE
# frame time relative to Principled-SSS). Prints the reports' paths, the
# timing tables and the fits. DEMO_ARGS adds or overrides oss-compare options.
DEMO_ARGS ?=
DEMO_SCENES := bunny head
DEMO_MODELS := --models brdf,bssrdf,oss,oss-exact,principled-sss,groundtruth --engines eevee \
               --fit --fit-frames 1,41,81 --frames 1-120:20
DEMO_SMALL := --resolution 192x108 --samples 16 --groundtruth-samples 128 --reference-cache out/reference-cache \
              --mitsuba-frame 41 --mitsuba-samples 128
demo: build
	PYTHONPATH=$(BUILD_DIR)/plugin $(PYTHON) plugin/oss_table.py --preset paper_skin-paper
	@for s in $(DEMO_SCENES); do \
	  $(BUILD_DIR)/bin/oss-compare --scene $$s $(DEMO_MODELS) $(DEMO_SMALL) --out out/demo-$$s $(DEMO_ARGS) || exit $$?; \
	  PYTHONPATH=compare:python-addon:$(BUILD_DIR)/plugin $(PYTHON) -m oss_compare.docs --fit-sheet out/demo-$$s \
	    --frames 21,61 --png docs/fit_$$s.png || exit $$?; \
	  cp out/demo-$$s/fidelity_cost_eevee.png docs/fidelity_$$s.png || exit $$?; \
	done

# Publication quality: the classic scenes at 960x540 against 1024-sample
# references (hours on 2 cores), then the character: its close-up with the
# fit on frames 1 and 61 (frames 31 and 91 back-lit, held out;
# docs/fit_closeup.png) and the full body in EEVEE and Cycles, every model.
DEMO_FULL := --resolution 960x540 --samples 16 --groundtruth-samples 1024 --reference-cache out/reference-cache \
             --mitsuba-frame 41 --mitsuba-samples 1024
DEMO_REFERENCE := --resolution 480x270 --samples 16 --groundtruth-samples 1024 --reference-cache out/reference-cache
demo-full: build
	@for s in bunny dragon head; do \
	  $(BUILD_DIR)/bin/oss-compare --scene $$s $(DEMO_MODELS) $(DEMO_FULL) --out out/demo-full-$$s $(DEMO_ARGS) \
	    || exit $$?; \
	done
	$(BUILD_DIR)/bin/oss-compare --scene character --camera closeup --fit --fit-frames 1,61 \
	  --models brdf,bssrdf,oss,oss-exact,principled-sss,groundtruth --engines eevee \
	  --frames 1-120:30 $(DEMO_REFERENCE) --out out/demo-closeup $(DEMO_ARGS)
	PYTHONPATH=compare:python-addon:$(BUILD_DIR)/plugin $(PYTHON) -m oss_compare.docs --fit-sheet out/demo-closeup \
	  --frames 31,91 --png docs/fit_closeup.png
	$(BUILD_DIR)/bin/oss-compare --scene character \
	  --models brdf,bssrdf,oss,oss-exact,principled,principled-sss,groundtruth --engines eevee,cycles \
	  --frames 1-120:30 $(DEMO_REFERENCE) --out out/demo $(DEMO_ARGS)

bench: build
	$(BUILD_DIR)/bench/oss_bench
	$(BUILD_DIR)/bench/oss_fit_bench
	PYTHONPATH=$(BUILD_DIR)/plugin $(PYTHON) bench/compare_numpy.py
	$(PYTHON) bench/shader_cost.py --oss-glsl $(BUILD_DIR)/glsl/oss-glsl
	$(PYTHON) bench/shader_cost_lights.py --oss-glsl $(BUILD_DIR)/glsl/oss-glsl
	$(BUILD_DIR)/bench/oss_gles_frame_time 3 5
	$(PYTHON) bench/threejs_frame_time.py --oss-glsl $(BUILD_DIR)/glsl/oss-glsl
	PYTHONPATH=$(BUILD_DIR)/plugin $(PYTHON) bench/threejs_head_to_head.py --oss-glsl $(BUILD_DIR)/glsl/oss-glsl
	$(PYTHON) bench/compare_timing.py --oss-compare $(BUILD_DIR)/bin/oss-compare
	@if [ -f out/demo-closeup/fit/oss-fitted.json ]; then \
	  $(PYTHON) bench/compare_timing.py --oss-compare $(BUILD_DIR)/bin/oss-compare --out out/timing-fitted \
	    --preset-file out/demo-closeup/fit/oss-fitted.json; \
	else echo "make bench: skipped the fitted OSS's timing: run make demo-full first (out/demo-closeup/fit/oss-fitted.json)"; fi
	@if [ -f out/demo-closeup/fit/oss-exact-fitted.json ]; then \
	  $(PYTHON) bench/compare_timing.py --oss-compare $(BUILD_DIR)/bin/oss-compare --out out/timing-exact-fitted \
	    --preset-file out/demo-closeup/fit/oss-exact-fitted.json; \
	else echo "make bench: skipped the fitted exact OSS's timing: run make demo-full first (out/demo-closeup/fit/oss-exact-fitted.json)"; fi
	PYTHONPATH=$(ADDON_PYTHONPATH) blender -b --factory-startup --python-use-system-env --python-exit-code 1 \
	  --python bench/eevee_closure_cost.py -- --preset-file presets/fitted/skin1_oss_closeup.json
	$(PYTHON) bench/compare_dask.py --oss-compare $(BUILD_DIR)/bin/oss-compare
	@if [ -x .venv/bin/python ]; then \
	  for s in bunny head; do .venv/bin/python bench/mitsuba_crosscheck.py --scene $$s --frame 41 \
	    --out out/mitsuba-$$s || exit $$?; done; \
	else echo "make bench: skipped the Mitsuba cross-check of the classic scenes: no .venv (make deps)"; fi

# The README's picture: the character close up, scene-lit OSS, oss-exact,
# Principled with subsurface and the ground truth side by side (a few minutes).
docs-images: build
	PYTHONPATH=compare:python-addon:$(BUILD_DIR)/plugin $(PYTHON) -m oss_compare.docs --oss-compare $(BUILD_DIR)/bin/oss-compare \
	  --out out/docs --png docs/scene_lit_character.png
	PYTHONPATH=$(BUILD_DIR)/plugin $(PYTHON) tests/web/test_threejs.py --oss-glsl $(BUILD_DIR)/glsl/oss-glsl \
	  --work $(BUILD_DIR)/docs-threejs --screenshot docs/threejs.png
	PYTHONPATH=compare:python-addon:$(BUILD_DIR)/plugin $(PYTHON) -m oss_compare.preset_grid \
	  --oss-compare $(BUILD_DIR)/bin/oss-compare --out out/presets --png docs/preset_grid.png

# Blender 4.3 (Debian 13 trixie) and 5.2 (Debian sid) in cached chroots made by
# tools/blender-chroot (under /var/cache/oss-material/chroots, outside the clone):
# the module is built inside each with that chroot's Python into build-SUITE/,
# then the smoke render, a tiny oss-compare run with every model and CTest's
# blender.* tests run there (so the sphere's shared plain path tracing at the
# 512 samples that blender.groundtruth's (c) needs, not the 1536 of the
# Mitsuba cross-check, which runs on the host). Root only; `make test` runs
# it as root.
BLENDER_SUITES ?= trixie sid
# The tiny oss-compare run in each chroot: every model, both engines.
COMPARE_SMOKE_MODELS := brdf,bssrdf,oss,brdf-exact,bssrdf-exact,oss-exact,principled,principled-sss,groundtruth
BLENDER_CHROOT := tools/blender-chroot
BLENDER_SUITE_TARGETS := $(addprefix test-blender-,$(BLENDER_SUITES))
.PHONY: $(BLENDER_SUITE_TARGETS)

# The suites side by side, each one's output whole when it ends: their starts
# and ends (a build, the smoke renders) leave cores idle that the other one's
# tests take (docs/development.md, "Tests").
test-blenders:
	@echo "test-blenders: the Blender tests on $(BLENDER_SUITES) side by side; each one's output when it ends"
	@$(MAKE) --no-print-directory -j 2 --output-sync=target $(BLENDER_SUITE_TARGETS)

$(BLENDER_SUITE_TARGETS): test-blender-%:
	$(BLENDER_CHROOT) ensure $*
	$(BLENDER_CHROOT) info $*
	$(BLENDER_CHROOT) run $* -- cmake -S . -B build-$* -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
	  -DOSS_PYTHON=/usr/bin/python3 -DOSS_BUILD_TESTS=ON -DOSS_BUILD_BENCH=OFF -DOSS_SPHERE_PLAIN_SPP=512
	$(BLENDER_CHROOT) run $* -- cmake --build build-$* -j $(JOBS) --target oss_python oss-glsl addon
	$(BLENDER_CHROOT) run $* -- env PYTHONPATH=$(CURDIR)/python-addon:$(CURDIR)/build-$*/plugin \
	  blender -b --factory-startup --python-use-system-env --python-exit-code 1 \
	  --python tests/blender/smoke_render.py
	$(BLENDER_CHROOT) run $* -- build-$*/bin/oss-compare --scene character --models $(COMPARE_SMOKE_MODELS) \
	  --engines eevee,cycles --frames 1 --resolution 48x27 --samples 1 --groundtruth-samples 4 \
	  --out build-$*/compare-smoke
	@$(BLENDER_CHROOT) run $* -- ctest --test-dir build-$* --output-on-failure -j $(CHROOT_TEST_JOBS) -R '^blender\.'; \
	  status=$$?; tools/test-counts build-$* '^blender\.' --label "$* $$($(BLENDER_CHROOT) run $* -- blender --version 2>/dev/null | head -n1): "; \
	  exit $$status

# The slab calibration of every preset's OSS (oss_compare.calibrate: adding-
# doubling, iadpython in .venv) into presets/calibrated/ (a minute or two);
# tests/batch/test_calibrate.py fails when the committed files are not current.
presets: build
	PYTHONPATH=compare:$(BUILD_DIR)/plugin .venv/bin/python -m oss_compare.calibrate --out presets/calibrated

# The parameter and input tables of docs/parameters.md, from the core's table
# and the add-on's inputs (tests/python/test_readme_tables.py fails when stale).
readme: build
	PYTHONPATH=$(BUILD_DIR)/plugin $(PYTHON) plugin/readme_tables.py docs/parameters.md

# The asset library (README "The asset library"): every preset in every model,
# and every fitted preset file presets/fitted/*.json, as a material asset with a
# preview rendered in EEVEE on a shader ball. The add-on's packages carry it
# (python-addon/package.cmake), so the zip is made again after it.
ASSETS_DIR := $(abspath $(BUILD_DIR))/assets
ADDON_PYTHONPATH = $(CURDIR)/python-addon:$(abspath $(BUILD_DIR))/plugin
assets: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j $(JOBS) --target oss_python
	rm -f $(BUILD_DIR)/python-addon/oss_material-*.zip
	PYTHONPATH=$(ADDON_PYTHONPATH) blender -b --factory-startup --python-use-system-env --python-exit-code 1 \
	  --python tools/make_assets.py -- --out $(ASSETS_DIR)

# The README's screenshots (docs/ui_panel.png, docs/ui_node.png,
# docs/ui_asset_browser.png): Blender with a window under Xvfb.
screenshots: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j $(JOBS) --target oss_python
	test -f $(ASSETS_DIR)/oss_material_assets.blend || $(MAKE) --no-print-directory assets
	PYTHONPATH=$(ADDON_PYTHONPATH) xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup \
	  --python-use-system-env -p 0 0 1600 1000 --python tools/screenshots.py -- --assets $(ASSETS_DIR) \
	  --out $(CURDIR)/docs

# The add-on's two packages, in dist/:
# - oss_material-VERSION.zip, the legacy add-on for Blender 3.4 (Preferences >
#   Add-ons > Install...), with this build's native module (Python 3.11);
# - oss_material-VERSION-extension.zip, the extension for Blender 4.2 and later
#   (Preferences > Get Extensions > Install from Disk), with one native module
#   per supported Python: 3.11 from $(BUILD_DIR)/, 3.13 and 3.14 built in the
#   Debian 13 (trixie) and sid chroots into build-trixie/ and build-sid/,
#   configured as test-blender-% does; `blender --command extension build`
#   (Blender 4.3, trixie) packages it and `extension validate` checks it in
#   Blender 4.3 and 5.2.
# The chroots need root (debootstrap, chroot, mount): run by another user,
# `make addon` writes the zip only and says that it skipped the extension.
ADDON_VERSION := $(shell sed -n 's/^project.oss_material VERSION \([0-9.]*\).*/\1/p' CMakeLists.txt)
ADDON_EXTENSION := dist/oss_material-$(ADDON_VERSION)-extension.zip
ADDON_EXTENSION_SUITES := trixie sid
ADDON_MODULES_DIR := build-trixie/python-addon/dist_modules
.PHONY: addon-extension $(addprefix addon-module-,$(ADDON_EXTENSION_SUITES))

addon: build
	cmake --build $(BUILD_DIR) --target addon
	mkdir -p dist && cp $(BUILD_DIR)/python-addon/oss_material-$(ADDON_VERSION).zip dist/
	@echo "make addon: dist/oss_material-$(ADDON_VERSION).zip (Blender 3.4: Preferences > Add-ons > Install...)"
ifeq ($(IS_ROOT),yes)
	$(MAKE) --no-print-directory addon-extension
else
	@echo "make addon: skipped $(ADDON_EXTENSION) (Blender 4.2 and later): it needs the native modules" \
	  "for Python 3.13 and 3.14, built in Debian chroots, and tools/blender-chroot needs root" \
	  "(debootstrap, chroot, mount); run 'sudo make addon' to build it too"
endif

# The native module of each chroot's Python (the configuration of test-blender-%).
$(addprefix addon-module-,$(ADDON_EXTENSION_SUITES)): addon-module-%:
	$(BLENDER_CHROOT) ensure $*
	$(BLENDER_CHROOT) run $* -- cmake -S . -B build-$* -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
	  -DOSS_PYTHON=/usr/bin/python3 -DOSS_BUILD_TESTS=ON -DOSS_BUILD_BENCH=OFF -DOSS_SPHERE_PLAIN_SPP=512
	$(BLENDER_CHROOT) run $* -- cmake --build build-$* -j $(JOBS) --target oss_addon_python

# The modules are copied into the repository first, which the chroots see at
# the same path (BUILD_DIR may lie outside it).
addon-extension: $(addprefix addon-module-,$(ADDON_EXTENSION_SUITES))
	rm -rf $(ADDON_MODULES_DIR) && mkdir -p $(ADDON_MODULES_DIR) dist
	cp $(BUILD_DIR)/plugin/addon/oss.cpython-*.so $(foreach s,$(ADDON_EXTENSION_SUITES),build-$(s)/plugin/addon/oss.cpython-*.so) \
	  $(ADDON_MODULES_DIR)/
	$(BLENDER_CHROOT) run trixie -- cmake -DKIND=extension -DVERSION=$(ADDON_VERSION) -DBLENDER=blender \
	  -DOUTPUT=$(CURDIR)/$(ADDON_EXTENSION) -DSTAGE=$(CURDIR)/build-trixie/python-addon/dist_extension_stage \
	  -DMODULES=$$(ls -d $(CURDIR)/$(ADDON_MODULES_DIR)/oss.cpython-*.so | paste -sd:) -DASSETS=$(ASSETS_DIR) \
	  -P python-addon/package.cmake
	$(BLENDER_CHROOT) run sid -- blender --factory-startup --command extension validate $(CURDIR)/$(ADDON_EXTENSION)
	@echo "make addon: $(ADDON_EXTENSION) (Blender 4.2 and later: Preferences > Get Extensions > Install from Disk;" \
	  "native modules: $$(cd $(ADDON_MODULES_DIR) && ls oss.cpython-*.so | paste -sd' ' | sed 's/ /, /g'))"

clean:
	rm -rf $(BUILD_DIR)
