// The .prm adapter of the DEM RVE (coupling/parameters.h): defaults, mapping of every entry,
// rejection of bad values at parse time naming entry, value and range, the refused
// combinations, and the biaxial programme started at the material's own stress.
#include "coupling/parameters.h"
#include "coupling/template_cache.h"

#include "fem/linear_elastic.h"

#include <deal.II/base/parameter_handler.h>

#include <gtest/gtest.h>

#include "dem/state_io.h"

#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

namespace
{
std::ostringstream &log_stream()
{
  static std::ostringstream log;
  return log;
}

const fem::MaterialPlugins &plugins()
{
  static const fem::MaterialPlugins p = {coupling::dem_rve_material_plugin(log_stream())};
  return p;
}

/// A biaxial .prm with the DEM RVE and `extra` appended in subsection DEM RVE.
std::string prm(const std::string &extra, const std::string &problem = "biaxial")
{
  return "subsection Problem\n  set Type = " + problem +
         "\nend\n"
         "subsection Loading\n  set Initial pressure = 100e3\nend\n"
         "subsection Material\n  set Type = dem rve\nend\n"
         "subsection DEM RVE\n" +
         extra + "end\n";
}

fem::RunParameters read(const std::string &text)
{
  return fem::read_parameters_from_string(text, ".", plugins());
}

/// The message of the std::runtime_error that parsing `text` throws ("" if none).
std::string rejection(const std::string &text)
{
  try
    {
      read(text);
    }
  catch (const std::runtime_error &e)
    {
      return e.what();
    }
  return "";
}

void expect_contains(const std::string &message, const std::string &part)
{
  EXPECT_NE(message.find(part), std::string::npos) << "message does not contain '" << part << "':\n"
                                                   << message;
}

/// Reads subsection DEM RVE of `text` directly (no material is made).
coupling::DemRveSetup setup(const std::string &extra, double pressure)
{
  dealii::ParameterHandler h;
  coupling::declare_dem_rve_parameters(h);
  h.parse_input_from_string("subsection DEM RVE\n" + extra + "end\n", "", false);
  return coupling::parse_dem_rve_parameters(h, pressure);
}
} // namespace

TEST(CouplingParameters, DefaultsAreTheMaterialDefaults)
{
  const coupling::DemRveSetup      s = setup("", 160e3);
  const coupling::DemRveParameters d;
  EXPECT_EQ(s.preparation.cells, 5);
  EXPECT_EQ(s.preparation.seed, 1u);
  EXPECT_EQ(s.preparation.grain_size, 0.01);
  EXPECT_EQ(s.preparation.pressure, 160e3);
  EXPECT_EQ(s.preparation.seed_policy, coupling::SeedPolicy::shared_template);
  EXPECT_EQ(s.preparation.preparation_friction,
            dem::PeriodicPreparationParameters().preparation_friction);
  EXPECT_EQ(coupling::rve_preparation_parameters(s.preparation).preparation_friction, 0.25);
  EXPECT_EQ(s.material.strain_rate, d.strain_rate);
  EXPECT_EQ(s.material.minimum_ramp_time, d.minimum_ramp_time);
  EXPECT_DOUBLE_EQ(s.material.relaxation.stress_scale, 16.0) << "1e-4 of 160 kPa";
  EXPECT_EQ(s.material.relaxation.kinetic_tolerance, d.relaxation.kinetic_tolerance);
  EXPECT_EQ(s.material.relaxation.unbalanced_tolerance, d.relaxation.unbalanced_tolerance);
  EXPECT_EQ(s.material.relaxation.check_interval, d.relaxation.check_interval);
  EXPECT_EQ(s.material.relaxation.max_steps, d.relaxation.max_steps);
  EXPECT_EQ(s.material.tangent_method, dem::TangentMethod::probe);
  EXPECT_EQ(s.material.probe_scheme, dem::ProbeScheme::forward);
  EXPECT_EQ(s.material.probe_size, d.probe_size);
  EXPECT_EQ(s.material.initial_stress_tolerance, d.initial_stress_tolerance);
}

TEST(CouplingParameters, EveryEntryIsRead)
{
  const coupling::DemRveSetup s = setup("set Cells = 7\nset Grain size = 0.02\nset Seed = 9\n"
                                        "set Strain rate = 2\nset Minimum ramp time = 1e-3\n"
                                        "set Relaxation stress scale = 1e-3\n"
                                        "set Kinetic tolerance = 0.5\n"
                                        "set Unbalanced force tolerance = 1e-4\n"
                                        "set Check interval = 20\nset Maximum steps = 1000\n"
                                        "set Tangent method = elastic\nset Probe scheme = central\n"
                                        "set Probe size = 1e-4\n"
                                        "set Initial stress tolerance = 0.05\n"
                                        "set Friction = 0.4\n"
                                        "set Preparation friction = 0.1\n"
                                        "set Weak zone = 0, 0.01, 0.02, 0.03\n"
                                        "set Weak zone friction = 0.05\n",
                                        50e3);
  EXPECT_EQ(s.preparation.cells, 7);
  EXPECT_EQ(s.preparation.grain_size, 0.02);
  EXPECT_EQ(s.preparation.seed, 9u);
  EXPECT_EQ(s.preparation.pressure, 50e3);
  EXPECT_EQ(s.material.strain_rate, 2.);
  EXPECT_EQ(s.material.minimum_ramp_time, 1e-3);
  EXPECT_DOUBLE_EQ(s.material.relaxation.stress_scale, 50.);
  EXPECT_EQ(s.material.relaxation.kinetic_tolerance, 0.5);
  EXPECT_EQ(s.material.relaxation.unbalanced_tolerance, 1e-4);
  EXPECT_EQ(s.material.relaxation.check_interval, 20);
  EXPECT_EQ(s.material.relaxation.max_steps, 1000);
  EXPECT_EQ(s.material.tangent_method, dem::TangentMethod::elastic);
  EXPECT_EQ(s.material.probe_scheme, dem::ProbeScheme::central);
  EXPECT_EQ(s.material.probe_size, 1e-4);
  EXPECT_EQ(s.material.initial_stress_tolerance, 0.05);
  EXPECT_EQ(s.preparation.preparation_friction, 0.1);
  EXPECT_EQ(coupling::rve_preparation_parameters(s.preparation).preparation_friction, 0.1)
      << "the preparation friction reaches the DEM preparation";
  EXPECT_EQ(s.preparation.friction, 0.4);
  EXPECT_EQ(coupling::rve_simulation_parameters(s.preparation).contact.friction, 0.4)
      << "the friction reaches the RVE's contact law";
  EXPECT_EQ(coupling::rve_simulation_parameters(setup("", 1e5).preparation).contact.friction,
            dem::ContactParameters().friction)
      << "the default is Table 3.1's mu";
  ASSERT_TRUE(s.weak_zone.has_value());
  EXPECT_EQ(s.weak_zone->x0, 0.);
  EXPECT_EQ(s.weak_zone->y0, 0.01);
  EXPECT_EQ(s.weak_zone->x1, 0.02);
  EXPECT_EQ(s.weak_zone->y1, 0.03);
  EXPECT_EQ(s.weak_zone->friction, 0.05);
  EXPECT_FALSE(setup("", 1e5).weak_zone.has_value()) << "no weak zone by default";
  EXPECT_EQ(setup("set Tangent method = condensed\n", 1e5).material.tangent_method,
            dem::TangentMethod::condensed);
}

// A template prepared with another μ is another template: the cache's key carries it.
TEST(CouplingParameters, TheTemplateCacheKeyCarriesTheFriction)
{
  coupling::RvePreparationParameters p;
  const std::string                  thesis = coupling::template_cache_header(p);
  p.friction                                = 0.5;
  const std::string rough                   = coupling::template_cache_header(p);
  EXPECT_NE(thesis, rough);
  expect_contains(rough, "contact ");
  expect_contains(rough, " 0.5 ");
}

TEST(CouplingParameters, FedemSelectsThePluginWithoutPreparing)
{
  const fem::RunParameters p = read(prm("set Cells = 4\n"));
  EXPECT_EQ(p.material, "dem rve");
  EXPECT_TRUE(static_cast<bool>(p.material_factory)) << "the plugin sets the factory";
  EXPECT_TRUE(log_stream().str().empty()) << "parsing must not prepare a sample";
  EXPECT_FALSE(static_cast<bool>(read("").material_factory)) << "built-in material: no factory";
  const std::string defaults = fem::default_parameters(plugins());
  expect_contains(defaults, "subsection DEM RVE");
  expect_contains(defaults, "Tangent method");
  expect_contains(defaults, "dem rve");
  EXPECT_EQ(fem::default_parameters().find("DEM RVE"), std::string::npos)
      << "fem alone knows nothing of the DEM";
}

TEST(CouplingParameters, BadValuesAreRejectedNamingEntryValueAndRange)
{
  struct Case
  {
    std::string line, entry, value, range;
  };
  const Case cases[] = {
      {"set Cells = 2", "Cells", "2", "3...100"},
      {"set Probe size = 0.5", "Probe size", "0.5", "1e-12...0.01"},
      {"set Strain rate = -1", "Strain rate", "-1", "1e-09...1e+09"},
      {"set Relaxation stress scale = 0", "Relaxation stress scale", "0", "1e-12...1"},
      {"set Maximum steps = 0", "Maximum steps", "0", "1...2000000000"},
      {"set Tangent method = exact", "Tangent method", "exact", "probe|condensed|elastic"},
      {"set Probe scheme = backward", "Probe scheme", "backward", "forward|central"},
      {"set Preparation friction = 0.3", "Preparation friction", "0.3", "0...0.25"},
      {"set Friction = 0", "Friction", "0", "1e-06...10"},
      {"set Friction = 0.5\nset Preparation friction = 0.6",
       "Preparation friction",
       "0.6",
       "0...0.5"},
      {"set Weak zone = 0, 0, 0.01, 0.01\nset Weak zone friction = 0.3",
       "Weak zone",
       "0.3",
       "0.25"},
  };
  for (const char *zone : {"1, 2, 3", "0, 0, 0.01, x", "0.02, 0, 0.01, 0.03"})
    {
      const std::string m = rejection(prm(std::string("set Weak zone = ") + zone + "\n"));
      ASSERT_FALSE(m.empty()) << zone << " was accepted";
      expect_contains(m, "Weak zone");
      expect_contains(m, zone);
    }
  for (const Case &c : cases)
    {
      const std::string m = rejection(prm(c.line + "\n"));
      ASSERT_FALSE(m.empty()) << c.line << " was accepted";
      expect_contains(m, c.entry);
      expect_contains(m, c.value);
      expect_contains(m, c.range);
    }
}

// The Protocol entries override the knobs of the update preset one by one; empty and
// 'preset' keep the preset's; a bad value names its entry; legacy takes none.
TEST(CouplingParameters, ProtocolEntriesOverrideThePreset)
{
  const auto fast = setup("", 160e3).material.protocol;
  EXPECT_EQ(fast.inertial_number, dem::protocol_preset("fast").inertial_number);
  const auto o =
      setup("set Protocol inertial number = 1.5e-4\nset Protocol relaxation = viscous\n"
            "set Protocol stress tolerance = 2e-3\nset Protocol maximum steps = 5000\n"
            "set Protocol integrator = gear\nset Protocol dt fraction = 0.5\n"
            "set Protocol force tolerance = 3e-3\nset Protocol clip = sutherland-hodgman\n",
            160e3)
          .material.protocol;
  EXPECT_EQ(o.inertial_number, 1.5e-4);
  EXPECT_EQ(o.scheme, dem::RelaxationScheme::viscous);
  EXPECT_EQ(o.stress_tolerance, 2e-3);
  EXPECT_EQ(o.force_tolerance, 3e-3);
  EXPECT_EQ(o.max_steps, 5000);
  EXPECT_EQ(o.integrator, "gear");
  EXPECT_EQ(o.dt_fraction, 0.5);
  EXPECT_EQ(o.clip, "sutherland-hodgman");
  EXPECT_EQ(fast.clip, "walk");
  const auto a =
      setup("set Update protocol = accurate\nset Protocol stress tolerance = 5e-3\n", 160e3)
          .material.protocol;
  EXPECT_EQ(a.inertial_number, dem::protocol_preset("accurate").inertial_number);
  EXPECT_EQ(a.stress_tolerance, 5e-3);

  std::string m = rejection(prm("set Protocol inertial number = fast\n"));
  expect_contains(m, "Protocol inertial number");
  expect_contains(m, "fast");
  m = rejection(prm("set Protocol inertial number = 3e-4 per step\n"));
  expect_contains(m, "Protocol inertial number");
  m = rejection(prm("set Protocol dt fraction = 1.5\n"));
  expect_contains(m, "dt_fraction");
  expect_contains(m, "1.5");
  m = rejection(prm("set Update protocol = legacy\nset Protocol relaxation = fire\n"));
  expect_contains(m, "legacy");
}

TEST(CouplingParameters, TemplatePoolSeedPolicy)
{
  const auto pool =
      setup("set Seed policy = template pool\nset Template pool size = 3\n", 160e3).preparation;
  EXPECT_EQ(pool.seed_policy, coupling::SeedPolicy::template_pool);
  EXPECT_EQ(pool.template_pool_size, 3);
  const std::string m = rejection(prm("set Template pool size = 0\n"));
  expect_contains(m, "Template pool size");
  // every template is used, and the index depends on the key alone
  std::set<int> used;
  for (std::uint64_t key = 0; key < 64; ++key)
    {
      const int k = coupling::pool_index(key, 4);
      ASSERT_GE(k, 0);
      ASSERT_LT(k, 4);
      EXPECT_EQ(k, coupling::pool_index(key, 4));
      used.insert(k);
    }
  EXPECT_EQ(used.size(), 4u);
  EXPECT_THROW(coupling::pool_index(1, 0), std::invalid_argument);
}

TEST(CouplingParameters, TemplatePoolSamplesEachTemplateOnceAndCopiesIt)
{
  coupling::RvePreparationParameters p;
  p.cells              = 3;
  p.seed               = 5;
  p.seed_policy        = coupling::SeedPolicy::template_pool;
  p.template_pool_size = 2;
  const auto sampler   = coupling::point_sampler(p);
  // two keys of each template, sampled from two threads at once
  std::uint64_t keys[2][2] = {};
  int           found[2]   = {0, 0};
  for (std::uint64_t key = 0; found[0] < 2 || found[1] < 2; ++key)
    {
      const int k = coupling::pool_index(key, 2);
      if (found[k] < 2)
        keys[k][found[k]++] = key;
    }
  // (HDF5 is not thread-safe: the bytes are taken on this thread afterwards)
  std::optional<dem::PreparedSample> samples[2][2];
  std::thread                        other([&] {
    samples[0][1] = sampler(keys[0][1]);
    samples[1][1] = sampler(keys[1][1]);
  });
  samples[1][0] = sampler(keys[1][0]);
  samples[0][0] = sampler(keys[0][0]);
  other.join();
  std::string bytes[2][2];
  for (int k = 0; k < 2; ++k)
    for (int c = 0; c < 2; ++c)
      bytes[k][c] = dem::save_state_bytes(samples[k][c]->assembly);
  EXPECT_EQ(bytes[0][0], bytes[0][1]) << "one template, one sample";
  EXPECT_EQ(bytes[1][0], bytes[1][1]) << "one template, one sample";
  EXPECT_NE(bytes[0][0], bytes[1][0]) << "two templates, two tessellations";
  // template k is the sample of seed point_seed(seed, k)
  coupling::RvePreparationParameters q = p;
  q.seed                               = coupling::point_seed(p.seed, 1);
  EXPECT_EQ(bytes[1][0], dem::save_state_bytes(coupling::prepare_rve_template(q).assembly));
  p.seed_policy = coupling::SeedPolicy::shared_template;
  EXPECT_THROW(coupling::point_sampler(p), std::invalid_argument);
}

TEST(CouplingParameters, PerPointSeedPolicy)
{
  EXPECT_EQ(setup("set Seed policy = per point\n", 160e3).preparation.seed_policy,
            coupling::SeedPolicy::per_point);
  EXPECT_TRUE(rejection(prm("set Seed policy = per point\n")).empty());
  // the point seed depends on the base seed and on the key, and is deterministic
  EXPECT_EQ(coupling::point_seed(3, 42), coupling::point_seed(3, 42));
  EXPECT_NE(coupling::point_seed(3, 42), coupling::point_seed(3, 43));
  EXPECT_NE(coupling::point_seed(3, 42), coupling::point_seed(4, 42));
  // the key names cell and quadrature index, not the loop position
  EXPECT_NE(fem::point_key("0_1:0", 0), fem::point_key("0_1:0", 1));
  EXPECT_NE(fem::point_key("0_1:0", 0), fem::point_key("0_1:1", 0));
  EXPECT_EQ(fem::point_key("1_0:", 2), fem::point_key("1_0:", 2));
}

TEST(CouplingParameters, RefusedCombinations)
{
  std::string m = rejection(prm("set Seed policy = random\n"));
  expect_contains(m, "Seed policy");
  expect_contains(m, "random");
  // A footing on RVEs of one initial stress needs a weightless layer.
  m = rejection("subsection Problem\n  set Type = footing\nend\n"
                "subsection Geometry\n  set Width = 4\n  set Height = 2\nend\n"
                "subsection Loading\n  set Unit weight = 18e3\nend\n"
                "subsection Material\n  set Type = dem rve\nend\n");
  expect_contains(m, "Loading/Unit weight");
  expect_contains(m, "18000");
  m = rejection("subsection Loading\n  set Initial pressure = 0\nend\n"
                "subsection Material\n  set Type = dem rve\nend\n");
  expect_contains(m, "Loading/Initial pressure");
}

// The programme of a DEM run starts at the prototype's own stress σ0: initial stress σ0
// everywhere, side traction σ0_xx at every λ of the axial stage (the mean lateral stress).
TEST(CouplingParameters, ProgrammeStartsAtTheMaterialStress)
{
  fem::RunParameters run         = read(prm(""));
  run.biaxial.confining_pressure = 300e3; // overridden: no confinement stage
  fem::LinearElastic material(1e8, 0.2);
  fem::Voigt         sigma0;
  sigma0[0] = -101e3;
  sigma0[1] = -99e3;
  sigma0[2] = 12.;
  material.set_initial_stress(sigma0, 0.);
  const fem::LoadProgramme programme = coupling::make_programme_at_material_stress(run, material);
  const dealii::Point<2>   x(0.3 * run.biaxial.width, 0.7 * run.biaxial.height);
  const fem::Voigt         s = programme.initial_stress(x);
  for (unsigned int i = 0; i < 3; ++i)
    EXPECT_EQ(s[i], sigma0[i]);
  ASSERT_EQ(programme.stages.size(), 1u);
  bool found = false;
  for (const auto &t : programme.stages[0].tractions)
    if (t.boundary_id == 1)
      for (double lambda : {0., 0.5, 1.})
        {
          found = true;
          EXPECT_DOUBLE_EQ(t.traction(dealii::Point<2>(run.biaxial.width, 0.01), lambda)[0],
                           sigma0[0]);
        }
  EXPECT_TRUE(found) << "the right side carries a traction";

  // Footing: the weightless layer at σ0, the surface loaded by −σ0_yy.
  run.problem             = "footing";
  run.footing.unit_weight = 1e3;
  EXPECT_THROW(coupling::make_programme_at_material_stress(run, material), std::runtime_error);
  run.footing.unit_weight          = 0;
  run.footing.surcharge            = 5e3; // overridden by −σ0_yy
  const fem::LoadProgramme footing = coupling::make_programme_at_material_stress(run, material);
  const dealii::Point<2>   y(0.3 * run.footing.width, 0.2 * run.footing.height);
  for (unsigned int i = 0; i < 3; ++i)
    EXPECT_EQ(footing.initial_stress(y)[i], sigma0[i]);
  EXPECT_DOUBLE_EQ(footing.initial_stress_zz(y), sigma0[0]);
  ASSERT_EQ(footing.stages.size(), 1u);
  found = false;
  for (const auto &t : footing.stages[0].tractions)
    if (t.boundary_id == 3)
      {
        found = true;
        EXPECT_DOUBLE_EQ(t.traction(dealii::Point<2>(0.01, run.footing.height), 1.)[1], sigma0[1]);
      }
  EXPECT_TRUE(found) << "the free surface carries the surcharge";
  run.problem = "cylinder";
  EXPECT_THROW(coupling::make_programme_at_material_stress(run, material), std::runtime_error);
}
