// Tools carry forward what they read, so the last document of a chain holds the whole
// story. By reference (the default): the output holds external links to what it
// carries from an input file, and only the tool's own results are new bytes; a piped
// input is carried by adding to its private spool. By copy: a self-contained document
// (links followed and copied), for archiving or moving.
#pragma once
#include <string>
#include <vector>

#include "grantraj/hdf5/h5.hpp"
#include "grantraj/io/document.hpp"

namespace grantraj::io {

enum class Carry { reference, copy };

//! "reference" or "copy"; anything else is a UsageError.
Carry parse_carry(const std::string& name);

//! The output of a tool that derives a document from `in`, at `path` ("-" = stdout):
//! `in`'s contents, less the names in `skip` (top-level names, or analysis/X,
//! observables/X and parameters/X), carried as `mode` says. An output that would replace a file the carried
//! links lead to (the input itself, or one of its sources) is carried by copy.
OutputDocument derive_document(const InputDocument& in, const std::string& path, Carry mode,
                               const std::vector<std::string>& skip = {});

//! Copies every top-level object of `from` into `to`, except the names in `skip`;
//! /parameters, /observables and /analysis are merged member by member. With `follow_links`,
//! external links are replaced by copies of what they lead to.
void copy_contents(hid_t from, hid_t to, const std::vector<std::string>& skip = {}, bool follow_links = false);

}  // namespace grantraj::io
