# The project's entry points, in the style of Blender's own GNUmakefile:
#   make deps   install the Debian packages the project needs (apt-get only)
#   make        configure and build into build/
#   make test   deps + build + every test (CTest: GoogleTest and pytest)
#   make demo   deps + build + the main job
#   make bench  deps + build + the benchmarks (Google Benchmark, numpy ratio)
#   make addon  deps + build + dist/oss_material-VERSION.zip, the installable add-on
#   make docs-images  deps + build + docs/scene_lit_character.png, the README's picture
#   make readme  deps + build + the README's generated tables (plugin/readme_tables.py)
#   make test-blenders  the smoke render and the Blender tests on Blender 4.3 and 5.2 (root;
#                       cached Debian chroots, tools/blender-chroot; not yet part of make test)
# Variables: BUILD_DIR (default build), BUILD_TYPE (default Release), JOBS.

BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
# Debian's Python: the one Blender embeds, with Debian's numpy and pytest.
PYTHON := /usr/bin/python3

# Each package and why: see README.md, "Dependencies".
DEB_PACKAGES := cmake make g++ pkg-config libglm-dev pybind11-dev python3-dev python3-numpy \
                python3-pytest libgtest-dev libbenchmark-dev libopencolorio-dev \
                glslang-tools spirv-tools libegl-dev libgles-dev libegl-mesa0 libgl1-mesa-dri \
                blender xvfb xauth python3-openimageio python3-matplotlib libembree-dev

SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

.PHONY: all deps build test demo bench addon docs-images readme test-blenders clean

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

$(BUILD_DIR)/CMakeCache.txt:
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DOSS_PYTHON=$(PYTHON)

build: deps $(BUILD_DIR)/CMakeCache.txt
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# The main job: the scene-lit models, the paper's OSS (oss-exact) and
# Principled with and without subsurface, in EEVEE and Cycles, against the
# path-traced ground truth (about 7 minutes on 2 cores); prints the report's
# path, the timing table and the thickness bake. DEMO_ARGS adds or overrides
# oss-compare options.
DEMO_ARGS ?=
demo: build
	PYTHONPATH=$(BUILD_DIR)/plugin $(PYTHON) plugin/oss_table.py --preset paper_skin
	$(BUILD_DIR)/bin/oss-compare --scene character \
	  --models brdf,bssrdf,oss,oss-exact,principled,principled-sss,groundtruth --engines eevee,cycles \
	  --frames 1-120:30 --resolution 960x540 --samples 16 --groundtruth-samples 256 \
	  --out out/demo $(DEMO_ARGS)

bench: build
	$(BUILD_DIR)/bench/oss_bench
	PYTHONPATH=$(BUILD_DIR)/plugin $(PYTHON) bench/compare_numpy.py
	$(PYTHON) bench/shader_cost.py --oss-glsl $(BUILD_DIR)/glsl/oss-glsl
	$(BUILD_DIR)/bench/oss_gles_frame_time 3 5
	$(PYTHON) bench/compare_timing.py --oss-compare $(BUILD_DIR)/bin/oss-compare

# The README's picture: the character close up, scene-lit OSS, oss-exact,
# Principled with subsurface and the ground truth side by side (a few minutes).
docs-images: build
	PYTHONPATH=python-addon $(PYTHON) -m oss_material.batch.docs --oss-compare $(BUILD_DIR)/bin/oss-compare \
	  --out out/docs --png docs/scene_lit_character.png

# Blender 4.3 (Debian 13 trixie) and 5.2 (Debian sid) in cached chroots made by
# tools/blender-chroot (under /var/cache/oss-material/chroots, outside the clone):
# the module is built inside each with that chroot's Python into build-SUITE/,
# then the smoke render and CTest's blender.* tests run there. Root only. Not
# yet run by `make test`: README "Blender versions" lists what still fails.
BLENDER_SUITES ?= trixie sid
BLENDER_CHROOT := tools/blender-chroot
BLENDER_SUITE_TARGETS := $(addprefix test-blender-,$(BLENDER_SUITES))
.PHONY: $(BLENDER_SUITE_TARGETS)

test-blenders: $(BLENDER_SUITE_TARGETS)

$(BLENDER_SUITE_TARGETS): test-blender-%:
	$(BLENDER_CHROOT) ensure $*
	$(BLENDER_CHROOT) info $*
	$(BLENDER_CHROOT) run $* -- cmake -S . -B build-$* -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
	  -DOSS_PYTHON=/usr/bin/python3 -DOSS_BUILD_TESTS=ON -DOSS_BUILD_BENCH=OFF
	$(BLENDER_CHROOT) run $* -- cmake --build build-$* -j $(JOBS) --target oss_python oss-glsl addon
	$(BLENDER_CHROOT) run $* -- env PYTHONPATH=$(CURDIR)/python-addon:$(CURDIR)/build-$*/plugin \
	  blender -b --factory-startup --python-use-system-env --python-exit-code 1 \
	  --python tests/blender/smoke_render.py
	$(BLENDER_CHROOT) run $* -- ctest --test-dir build-$* --output-on-failure -j $(JOBS) -R '^blender\.'

# The README's parameter and input tables, from the core's table and the
# add-on's inputs (tests/python/test_readme_tables.py fails when stale).
readme: build
	PYTHONPATH=$(BUILD_DIR)/plugin $(PYTHON) plugin/readme_tables.py README.md

addon: build
	cmake --build $(BUILD_DIR) --target addon
	mkdir -p dist && cp $(BUILD_DIR)/python-addon/oss_material-*.zip dist/
	@echo "make addon: $$(ls dist/oss_material-*.zip) (Blender: Preferences > Add-ons > Install)"

clean:
	rm -rf $(BUILD_DIR)
