#include "io/provenance.hpp"

#include <hdf5.h>

#include <cmath>
#include <type_traits>

#include "io/hdf5_handle.hpp"
#include "io/hdf5_strings.hpp"
#include "io/shortest_decimal.hpp"

namespace declash::io {
namespace {

struct Visit {
  std::string context;
  Provenance* out;
};

herr_t read_one(hid_t group, const char* name, const H5A_info_t*, void* data) {
  Visit& visit = *static_cast<Visit*>(data);
  const std::string context = visit.context + "@" + name;
  const h5::Handle attribute = h5::check_handle(H5Aopen(group, name, H5P_DEFAULT), ErrorKind::bad_data, context, "cannot open");
  const h5::Handle type = h5::check_handle(H5Aget_type(attribute.get()), ErrorKind::bad_data, context, "no type");
  const h5::Handle space = h5::check_handle(H5Aget_space(attribute.get()), ErrorKind::bad_data, context, "no dataspace");
  ProvenanceAttribute a;
  a.name = name;
  if (h5::is_string_type(type.get())) {
    const std::vector<std::string> values = h5::read_string_attribute(attribute.get(), ErrorKind::bad_data, context);
    for (std::size_t i = 0; i < values.size(); ++i) a.text += (i ? ", " : "") + values[i];
  } else if (H5Sget_simple_extent_npoints(space.get()) == 1 &&
             (H5Tget_class(type.get()) == H5T_FLOAT || H5Tget_class(type.get()) == H5T_INTEGER)) {
    if (H5Tget_class(type.get()) == H5T_FLOAT && H5Tget_size(type.get()) == 4) {
      float value = 0;
      h5::check(H5Aread(attribute.get(), H5T_NATIVE_FLOAT, &value), ErrorKind::bad_data, context, "cannot read");
      a.text = shortest_decimal_text(value);
      a.number = static_cast<double>(value);
    } else if (H5Tget_class(type.get()) == H5T_FLOAT) {
      double value = 0;
      h5::check(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value), ErrorKind::bad_data, context, "cannot read");
      a.text = shortest_decimal_text(value);
      a.number = value;
    } else {
      long long value = 0;
      h5::check(H5Aread(attribute.get(), H5T_NATIVE_LLONG, &value), ErrorKind::bad_data, context, "cannot read");
      a.text = std::to_string(value);
      a.number = static_cast<double>(value);
    }
  } else {
    a.text = "(not shown)";
  }
  visit.out->attributes.push_back(std::move(a));
  return 0;
}

}  // namespace

const ProvenanceAttribute* Provenance::find(const std::string& name) const {
  for (const ProvenanceAttribute& a : attributes)
    if (a.name == name) return &a;
  return nullptr;
}

std::string Provenance::command() const {
  const ProvenanceAttribute* a = find("command");
  return a ? a->text : std::string();
}

bool Provenance::is_repair() const {
  const ProvenanceAttribute* a = find("repaired");
  return a && a->number && *a->number != 0.0;
}

std::string Provenance::input_checksum() const {
  const ProvenanceAttribute* a = find("input_checksum");
  return a ? a->text : std::string();
}

Provenance read_provenance(const std::string& path) {
  const h5::ErrorPrinterGuard quiet;
  Provenance provenance;
  const h5::Handle file =
      h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::bad_data, path, "cannot open");
  if (H5Lexists(file.get(), "provenance", H5P_DEFAULT) <= 0) {
    (void)h5::error_stack();
    return provenance;
  }
  const std::string context = path + ":/provenance";
  const h5::Handle group =
      h5::check_handle(H5Gopen2(file.get(), "provenance", H5P_DEFAULT), ErrorKind::bad_data, context, "cannot open");
  Visit visit{context, &provenance};
  hsize_t index = 0;
  h5::check(H5Aiterate2(group.get(), H5_INDEX_NAME, H5_ITER_INC, &index, read_one, &visit), ErrorKind::bad_data, context,
            "cannot list the attributes");
  return provenance;
}

std::int64_t StatsTotals::count(const std::string& name) const {
  for (const auto& [column, total] : counts)
    if (column == name) return total;
  return 0;
}

StatsTotals read_stats_totals(const std::string& path) {
  const h5::ErrorPrinterGuard quiet;
  StatsTotals totals;
  const h5::Handle file =
      h5::check_handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), ErrorKind::bad_data, path, "cannot open");
  if (H5Lexists(file.get(), "stats", H5P_DEFAULT) <= 0 || H5Lexists(file.get(), "stats/clips", H5P_DEFAULT) <= 0) {
    (void)h5::error_stack();
    return totals;
  }
  const std::string context = path + ":/stats/clips";
  const h5::Handle group =
      h5::check_handle(H5Gopen2(file.get(), "stats/clips", H5P_DEFAULT), ErrorKind::bad_data, context, "cannot open");
  for (const char* name : {"frames", "colliding_before", "colliding_after", "clean", "repaired", "reduced", "unchanged",
                           "invalid", "smoothed"}) {
    if (H5Lexists(group.get(), name, H5P_DEFAULT) <= 0) continue;
    const std::string where = context + "/" + name;
    const h5::Handle dataset = h5::check_handle(H5Dopen2(group.get(), name, H5P_DEFAULT), ErrorKind::bad_data, where, "cannot open");
    const h5::Handle type = h5::check_handle(H5Dget_type(dataset.get()), ErrorKind::bad_data, where, "no type");
    const h5::Handle space = h5::check_handle(H5Dget_space(dataset.get()), ErrorKind::bad_data, where, "no dataspace");
    if (H5Tget_class(type.get()) != H5T_INTEGER || H5Sget_simple_extent_ndims(space.get()) != 1) continue;
    std::vector<long long> values(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
    if (!values.empty())
      h5::check(H5Dread(dataset.get(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), ErrorKind::bad_data,
                where, "cannot read");
    std::int64_t sum = 0;
    for (const long long v : values) sum += v;
    totals.counts.emplace_back(name, sum);
  }
  return totals;
}

std::vector<std::string> apply_provenance_params(const Provenance& provenance, engine::Params& p) {
  std::vector<std::string> set;
  // every engine::Params field the writer records (io/hdf5_writer.cpp, write_provenance)
  engine::for_each_recorded_param(p, [&](const char* name, auto& field) {
    const ProvenanceAttribute* a = provenance.find(name);
    if (a == nullptr || !a->number) return;
    using Field = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<Field, float>) field = static_cast<float>(*a->number);
    else if constexpr (std::is_same_v<Field, int>) field = static_cast<int>(std::lround(*a->number));
    else field = *a->number != 0.0;
    set.push_back(name);
  });
  if (const ProvenanceAttribute* a = provenance.find("method"); a && engine::parse_method(a->text, p.method))
    set.push_back("method");
  return set;
}

}  // namespace declash::io
